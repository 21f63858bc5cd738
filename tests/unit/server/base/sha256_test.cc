// SHA-256 against the FIPS 180-4 / NIST CAVS example vectors, and the constant-time comparison.
#include "server/base/sha256.h"

#include <string>

#include <gtest/gtest.h>

namespace fieldtune {
namespace {

// Source: NIST FIPS 180-4 examples (SHA256.pdf, "abc" and the 448-bit message) and the empty string.
TEST(Sha256Test, NistVectors) {
  EXPECT_EQ(ToHex(Sha256("")), "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
  EXPECT_EQ(ToHex(Sha256("abc")), "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
  EXPECT_EQ(ToHex(Sha256("abcdbcdecdefdefgefghfghighijhijkijkljklmklmnlmnomnopnopq")),
            "248d6a61d20638b8e5c026930c3e6039a33ce45964ff2167f6ecedd419db06c1");
}

// Source: NIST, one million repetitions of 'a'.
TEST(Sha256Test, MillionAs) {
  EXPECT_EQ(ToHex(Sha256(std::string(1000000, 'a'))),
            "cdc76e5c9914fb9281a1c7e284d73e67f1809a48a497200e046d39ccc7112cd0");
}

TEST(Sha256Test, ConstantTimeEqual) {
  EXPECT_TRUE(ConstantTimeEqual(Sha256("token"), Sha256("token")));
  EXPECT_FALSE(ConstantTimeEqual(Sha256("token"), Sha256("tokem")));
}

}  // namespace
}  // namespace fieldtune
