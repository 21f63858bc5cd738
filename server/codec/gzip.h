// gzip (RFC 1952) compression of a response body, for bodies rendered once and served many times. Pure; thread-safe.
#pragma once

#include <string>
#include <string_view>

namespace fieldtune {

// `text` as one gzip member (zlib, default level).
std::string GzipCompress(std::string_view text);

// Whether an Accept-Encoding header value accepts gzip (a "gzip" or "*" coding without q=0).
bool AcceptsGzip(std::string_view accept_encoding);

}  // namespace fieldtune
