// AIP-158 paging of the listings (GET /studies, /tokens, /studies/{id}/trials): ?page_size and ?page_token in,
// next_page_token out; and the strict boolean query parameter. Pure functions of a request; thread-safe.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "server/http/routes.h"

namespace fieldtune {

// A larger ?page_size is served as this many (AIP-158: coerce, do not refuse).
inline constexpr std::int64_t kMaxPageSize = 1000;

struct PageRequest {
  std::int64_t size = 0;       // items on this page; 0 (no page_size): all the rest, as before paging
  std::int64_t after_key = 0;  // the last key of the previous page (0 on the first): items with greater keys follow
};

// The 400 invalid-parameter problem of query parameter `name`, named in the detail and in the extension member
// `parameter`.
Problem InvalidParameter(const std::string& name, std::string detail);

// ?name as a boolean: absent -> `fallback`, "true" / "false" -> that, anything else ("maybe", "1", "") a 400
// InvalidParameter problem.
Outcome BoolParam(const Context& ctx, const char* name, bool fallback, bool* out);

// Reads ?page_size (digits; 0 or absent: no limit; above kMaxPageSize: kMaxPageSize) and ?page_token (a token
// NextPageToken made for the same `scope`, i.e. the same listing with the same filters). Anything else is a 400
// InvalidParameter problem naming the parameter.
Outcome ParsePage(const Context& ctx, const std::string& scope, PageRequest* out);

// Cuts the page from `keys` (ascending): the indices of its items in `*first`..`*last` (exclusive), and the token
// of the next page ("" when this page reaches the end).
std::string CutPage(const PageRequest& page, const std::string& scope, const std::vector<std::int64_t>& keys,
                    std::size_t* first, std::size_t* last);

}  // namespace fieldtune
