// Bearer-token lookup: a known secret gives its name and role, an unknown or malformed one nothing, and the secret a
// thread remembers (Auth::Authenticate skips the hash for it) is never accepted for another secret, another Auth or
// before its own Auth knows it.
#include "server/http/auth.h"

#include <string>
#include <thread>

#include <gtest/gtest.h>

namespace fieldtune {
namespace {

const std::string kField = "ft_0123456789abcdef0123456789abcdef0123456789abcdef";
const std::string kRead = "ft_fedcba9876543210fedcba9876543210fedcba9876543210";  // same length as kField

std::string Bearer(const std::string& secret) { return "Bearer " + secret; }

void ExpectPrincipal(const std::optional<Principal>& who, const std::string& name, Role role) {
  ASSERT_TRUE(who);
  EXPECT_EQ(who->name, name);
  EXPECT_EQ(who->role, role);
}

TEST(AuthTest, KnownSecretGivesItsPrincipalEveryTime) {
  Auth auth;
  auth.Add("picker", Role::kField, Sha256(kField));
  auth.Add("viewer", Role::kRead, Sha256(kRead));
  for (int i = 0; i < 3; ++i) {  // the second and third time from the remembered secret
    ExpectPrincipal(auth.Authenticate(Bearer(kField)), "picker", Role::kField);
  }
  ExpectPrincipal(auth.Authenticate(Bearer(kRead)), "viewer", Role::kRead);
}

TEST(AuthTest, RememberedSecretDoesNotAcceptAnother) {
  Auth auth;
  auth.Add("picker", Role::kField, Sha256(kField));
  ASSERT_TRUE(auth.Authenticate(Bearer(kField)));
  std::string near = kField;
  near.back() = near.back() == '0' ? '1' : '0';  // one character off, same length
  EXPECT_FALSE(auth.Authenticate(Bearer(near)));
  EXPECT_FALSE(auth.Authenticate(Bearer(kField + "0")));
  EXPECT_FALSE(auth.Authenticate(Bearer(kField.substr(0, kField.size() - 1))));
  EXPECT_FALSE(auth.Authenticate("Basic " + kField));
  EXPECT_TRUE(auth.Authenticate(Bearer(kField)));
}

TEST(AuthTest, RememberedSecretBelongsToItsAuth) {
  Auth first;
  first.Add("picker", Role::kField, Sha256(kField));
  ASSERT_TRUE(first.Authenticate(Bearer(kField)));
  Auth second;  // in the same thread, without the token
  EXPECT_FALSE(second.Authenticate(Bearer(kField)));
  second.Add("admin", Role::kAdmin, Sha256(kField));
  ExpectPrincipal(second.Authenticate(Bearer(kField)), "admin", Role::kAdmin);
}

TEST(AuthTest, EachThreadLooksUpItsOwnSecret) {
  Auth auth;
  auth.Add("picker", Role::kField, Sha256(kField));
  auth.Add("viewer", Role::kRead, Sha256(kRead));
  ASSERT_TRUE(auth.Authenticate(Bearer(kField)));
  std::optional<Principal> seen;
  std::thread([&] { seen = auth.Authenticate(Bearer(kRead)); }).join();
  ExpectPrincipal(seen, "viewer", Role::kRead);
  ExpectPrincipal(auth.Authenticate(Bearer(kField)), "picker", Role::kField);
}

TEST(AuthTest, EmptyHeaderIsAnonymousAndMalformedIsRefused) {
  Auth auth;
  auth.Add("picker", Role::kField, Sha256(kField));
  std::optional<Principal> anonymous = auth.Authenticate("");
  ASSERT_TRUE(anonymous);
  EXPECT_EQ(anonymous->role, Role::kAnonymous);
  EXPECT_FALSE(auth.Authenticate("Bearer "));
  EXPECT_FALSE(auth.Authenticate("Bearer"));
}

}  // namespace
}  // namespace fieldtune
