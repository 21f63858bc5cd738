// Bearer-token authentication with roles (admin > field > read). Tokens are known only by their SHA-256 hashes and
// compared in constant time. Thread-safe.
#pragma once

#include <cstdint>
#include <mutex>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "core/status.h"
#include "server/base/sha256.h"
#include "server/http/auth_rate_limit.h"

namespace fieldtune {

enum class Role { kAnonymous = 0, kRead = 1, kField = 2, kAdmin = 3 };

const char* RoleName(Role role);
std::optional<Role> ParseRole(std::string_view name);

struct Principal {
  Role role = Role::kAnonymous;
  std::string name = "anonymous";
};

class Auth {
 public:
  // Adds a known token hash (from the store or a tokens file).
  void Add(const std::string& name, Role role, const Sha256Digest& hash);
  bool empty() const;

  // The principal for an Authorization header value ("Bearer <secret>"), or nullopt when the header is present
  // but the token is unknown or malformed. An empty header gives the anonymous principal. A thread's last accepted
  // secret is remembered (tokens are only ever added, so its principal stays): the same secret again, compared in
  // constant time, skips the hash and the lock.
  std::optional<Principal> Authenticate(std::string_view authorization) const;

  // A new random secret (URL-safe, 32 bytes of /dev/urandom as hex with a "ft_" prefix).
  static StatusOr<std::string> NewSecret();

  // The failed-authentication counters per client address (see auth_rate_limit.h).
  AuthRateLimit& failures() { return failures_; }

 private:
  struct Entry {
    std::string name;
    Role role;
    Sha256Digest hash;
  };
  const std::uint64_t id_ = NextId();  // tells this instance's remembered secret from another's
  static std::uint64_t NextId();
  mutable std::mutex mu_;
  std::vector<Entry> entries_;
  AuthRateLimit failures_;
};

}  // namespace fieldtune
