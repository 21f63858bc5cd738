// The dashboard's static files (--web DIR): a file's precompressed `<name>.gz` sibling sent with
// Content-Encoding: gzip when the browser accepts it, content-hashed names (vendor/plotly-<sha256 prefix>.min.js)
// with Cache-Control: immutable, every other file with an ETag (size and modification time) answered 304 when it
// still matches; scripts without a .gz sibling are gzipped on the fly (httplib compresses text/* itself). Internal to server/http (names httplib types). Thread-safe: stateless, reads files per request.
#pragma once

#include <string>
#include <string_view>

#include "server/http/http.h"

namespace fieldtune {

// The MIME type sent for a dashboard file, by its extension ("application/octet-stream" when unknown). JavaScript
// is application/x-javascript so httplib never compresses it on the fly (see http_server.cc).
std::string StaticContentType(std::string_view path);

// A name with a content hash before its extensions: "-" then 8 or more lowercase hex digits, then ".".
bool IsContentHashedName(std::string_view path);

// Whether an If-None-Match header names `etag` (or is "*").
bool ETagMatches(std::string_view if_none_match, std::string_view etag);

// Answers a GET or HEAD for a regular file under `web_dir` ("/" is index.html): true when `res` is filled (200 or
// 304), false to leave the request to httplib's mount and the API (not a file, an API path, another method).
bool ServeStaticFile(const std::string& web_dir, const httplib::Request& req, httplib::Response& res);

}  // namespace fieldtune
