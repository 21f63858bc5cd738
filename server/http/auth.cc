// Token lookup by constant-time comparison of hashes against every known token.
#include "server/http/auth.h"

#include <atomic>
#include <cstdio>

namespace fieldtune {

const char* RoleName(Role role) {
  switch (role) {
    case Role::kAdmin: return "admin";
    case Role::kField: return "field";
    case Role::kRead: return "read";
    case Role::kAnonymous: return "anonymous";
  }
  return "anonymous";
}

std::optional<Role> ParseRole(std::string_view name) {
  if (name == "admin") return Role::kAdmin;
  if (name == "field") return Role::kField;
  if (name == "read") return Role::kRead;
  return std::nullopt;
}

void Auth::Add(const std::string& name, Role role, const Sha256Digest& hash) {
  std::lock_guard<std::mutex> lock(mu_);
  for (const Entry& e : entries_) {
    if (ConstantTimeEqual(e.hash, hash)) return;
  }
  entries_.push_back({name, role, hash});
}

bool Auth::empty() const {
  std::lock_guard<std::mutex> lock(mu_);
  return entries_.empty();
}

namespace {

// Whether a and b are equal, in a time that depends on their lengths only.
bool ConstantTimeEqualText(std::string_view a, std::string_view b) {
  if (a.size() != b.size()) return false;
  unsigned char diff = 0;
  for (std::size_t i = 0; i < a.size(); ++i) diff |= static_cast<unsigned char>(a[i] ^ b[i]);
  return diff == 0;
}

// A thread's last accepted secret and its principal, for the Auth instance `owner` (0: none).
struct RememberedSecret {
  std::uint64_t owner = 0;
  std::string secret;
  Principal principal;
};
thread_local RememberedSecret remembered;

}  // namespace

std::uint64_t Auth::NextId() {
  static std::atomic<std::uint64_t> next{1};
  return next.fetch_add(1, std::memory_order_relaxed);
}

std::optional<Principal> Auth::Authenticate(std::string_view authorization) const {
  if (authorization.empty()) return Principal{};
  constexpr std::string_view kScheme = "Bearer ";
  if (authorization.size() <= kScheme.size() || authorization.substr(0, kScheme.size()) != kScheme) {
    return std::nullopt;
  }
  const std::string_view secret = authorization.substr(kScheme.size());
  if (remembered.owner == id_ && ConstantTimeEqualText(remembered.secret, secret)) return remembered.principal;
  Sha256Digest presented = Sha256(secret);
  std::lock_guard<std::mutex> lock(mu_);
  const Entry* found = nullptr;
  for (const Entry& e : entries_) {  // no early exit: the time does not depend on which token matched
    if (ConstantTimeEqual(e.hash, presented)) found = &e;
  }
  if (!found) return std::nullopt;
  remembered = {id_, std::string(secret), Principal{found->role, found->name}};
  return remembered.principal;
}

StatusOr<std::string> Auth::NewSecret() {
  std::FILE* f = std::fopen("/dev/urandom", "rb");
  if (!f) return UnavailableError("cannot read /dev/urandom");
  unsigned char bytes[24];
  std::size_t got = std::fread(bytes, 1, sizeof bytes, f);
  std::fclose(f);
  if (got != sizeof bytes) return UnavailableError("short read from /dev/urandom");
  static const char kHex[] = "0123456789abcdef";
  std::string secret = "ft_";
  for (unsigned char b : bytes) {
    secret.push_back(kHex[b >> 4]);
    secret.push_back(kHex[b & 15]);
  }
  return secret;
}

}  // namespace fieldtune
