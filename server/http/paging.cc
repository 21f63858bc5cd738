// Page tokens: base64url of "<scope>|<last key>" (opaque to clients; a token of another listing, other filters or
// an edited token is refused), and the strict boolean query parameter.
#include "server/http/paging.h"

#include <algorithm>

#include "server/base/decimal_text.h"

namespace fieldtune {
namespace {

constexpr char kAlphabet[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789-_";
constexpr std::size_t kMaxTokenLength = 400;

std::string Base64Url(const std::string& in) {
  std::string out;
  std::size_t i = 0;
  for (; i + 2 < in.size(); i += 3) {
    unsigned v = (static_cast<unsigned char>(in[i]) << 16) | (static_cast<unsigned char>(in[i + 1]) << 8) |
                 static_cast<unsigned char>(in[i + 2]);
    for (int shift = 18; shift >= 0; shift -= 6) out += kAlphabet[(v >> shift) & 63];
  }
  if (i < in.size()) {
    unsigned v = static_cast<unsigned char>(in[i]) << 16;
    if (i + 1 < in.size()) v |= static_cast<unsigned char>(in[i + 1]) << 8;
    out += kAlphabet[(v >> 18) & 63];
    out += kAlphabet[(v >> 12) & 63];
    if (i + 1 < in.size()) out += kAlphabet[(v >> 6) & 63];
  }
  return out;
}

std::optional<std::string> FromBase64Url(const std::string& in) {
  std::string out;
  unsigned v = 0;
  int bits = 0;
  for (char c : in) {
    const char* at = std::find(kAlphabet, kAlphabet + 64, c);
    if (at == kAlphabet + 64) return std::nullopt;
    v = (v << 6) | static_cast<unsigned>(at - kAlphabet);
    bits += 6;
    if (bits >= 8) {
      bits -= 8;
      out += static_cast<char>((v >> bits) & 0xFF);
    }
  }
  if (bits >= 6) return std::nullopt;  // a length no encoding has
  return out;
}

std::string Token(const std::string& scope, std::int64_t key) { return Base64Url(scope + "|" + std::to_string(key)); }

}  // namespace

Problem InvalidParameter(const std::string& name, std::string detail) {
  return Problem{ProblemKind::kInvalidParameter, std::move(detail), "", nlohmann::json{{"parameter", name}}};
}

Outcome BoolParam(const Context& ctx, const char* name, bool fallback, bool* out) {
  *out = fallback;
  if (!ctx.req.has_param(name)) return std::nullopt;
  const std::string value = ctx.req.get_param_value(name);
  if (value == "true" || value == "false") {
    *out = value == "true";
    return std::nullopt;
  }
  return InvalidParameter(name, std::string(name) + " must be true or false, not '" + value.substr(0, 40) + "'");
}

Outcome ParsePage(const Context& ctx, const std::string& scope, PageRequest* out) {
  *out = PageRequest{};
  if (ctx.req.has_param("page_size")) {
    std::int64_t size = 0;
    if (!ParseDecimalDigits(ctx.req.get_param_value("page_size"), 18, &size)) {
      return InvalidParameter("page_size", "page_size must be a non-negative integer (at most " +
                                               std::to_string(kMaxPageSize) + " are served)");
    }
    out->size = std::min(size, kMaxPageSize);
  }
  if (ctx.req.has_param("page_token")) {
    const std::string token = ctx.req.get_param_value("page_token");
    if (token.empty()) return std::nullopt;  // AIP-158: an empty token is the first page
    std::optional<std::string> text = token.size() <= kMaxTokenLength ? FromBase64Url(token) : std::nullopt;
    std::int64_t key = 0;
    const std::string prefix = scope + "|";
    if (!text || text->rfind(prefix, 0) != 0 || !ParseDecimalDigits(text->substr(prefix.size()), 18, &key) ||
        Token(scope, key) != token) {
      return InvalidParameter("page_token",
                              "page_token must be a next_page_token of this listing with the same filters");
    }
    out->after_key = key;
  }
  return std::nullopt;
}

std::string CutPage(const PageRequest& page, const std::string& scope, const std::vector<std::int64_t>& keys,
                    std::size_t* first, std::size_t* last) {
  *first = static_cast<std::size_t>(std::upper_bound(keys.begin(), keys.end(), page.after_key) - keys.begin());
  std::size_t rest = keys.size() - *first;
  *last = *first + (page.size > 0 ? std::min(rest, static_cast<std::size_t>(page.size)) : rest);
  return *last < keys.size() ? Token(scope, keys[*last - 1]) : std::string();
}

}  // namespace fieldtune
