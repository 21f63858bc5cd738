// Static dashboard files with precompressed gzip, immutable hashed names and ETags (see static_files.h).
#include "server/http/static_files.h"

#include <sys/stat.h>

#include <cctype>
#include <cstdio>
#include <fstream>
#include <iterator>

#include "server/codec/gzip.h"

namespace fieldtune {
namespace {

constexpr const char* kImmutable = "public, max-age=31536000, immutable";
constexpr const char* kRevalidate = "no-cache";  // may be stored, but asked again (ETag) before each use

std::string_view Extension(std::string_view path) {
  std::size_t slash = path.rfind('/');
  std::size_t dot = path.rfind('.');
  if (dot == std::string_view::npos || (slash != std::string_view::npos && dot < slash)) return {};
  return path.substr(dot + 1);
}

bool RegularFile(const std::string& path, struct stat* st) {
  return ::stat(path.c_str(), st) == 0 && S_ISREG(st->st_mode);
}

bool ReadFile(const std::string& path, std::string* out) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return false;
  out->assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  return static_cast<bool>(in) || in.eof();
}

// A validator from the file's size and modification time: cheap (no read of a 4.8 MB script to hash it) and
// changed by every rewrite of the file.
std::string ETagOf(const struct stat& st, bool gzip) {
  char buf[80];
  std::snprintf(buf, sizeof buf, "\"%llx-%llx%s\"", static_cast<unsigned long long>(st.st_size),
                static_cast<unsigned long long>(st.st_mtim.tv_sec) * 1000000000ULL +
                    static_cast<unsigned long long>(st.st_mtim.tv_nsec),
                gzip ? "-gz" : "");
  return buf;
}

// Scripts are sent gzip-compressed on the fly when no .gz sibling exists (httplib leaves
// application/x-javascript alone, see http_server.cc); up to this size, which covers the dashboard's own modules.
constexpr std::size_t kGzipOnTheFlyMax = 1 << 20;

bool IsScript(std::string_view path) {
  std::string_view ext = Extension(path);
  return ext == "js" || ext == "mjs" || ext == "json" || ext == "map" || ext == "webmanifest";
}

}  // namespace

std::string StaticContentType(std::string_view path) {
  std::string_view ext = Extension(path);
  if (ext == "html") return "text/html; charset=utf-8";
  if (ext == "css") return "text/css; charset=utf-8";
  if (ext == "js" || ext == "mjs") return "application/x-javascript";
  if (ext == "json" || ext == "map") return "application/json";
  if (ext == "webmanifest") return "application/manifest+json";
  if (ext == "svg") return "image/svg+xml";
  if (ext == "png") return "image/png";
  if (ext == "ico") return "image/x-icon";
  if (ext == "txt") return "text/plain; charset=utf-8";
  if (ext == "yaml") return "application/yaml";
  return "application/octet-stream";
}

bool IsContentHashedName(std::string_view path) {
  std::size_t slash = path.rfind('/');
  std::string_view name = slash == std::string_view::npos ? path : path.substr(slash + 1);
  for (std::size_t dash = name.find('-'); dash != std::string_view::npos; dash = name.find('-', dash + 1)) {
    std::size_t i = dash + 1;
    while (i < name.size() && (std::isdigit(static_cast<unsigned char>(name[i])) || (name[i] >= 'a' && name[i] <= 'f'))) ++i;
    if (i - dash - 1 >= 8 && i < name.size() && name[i] == '.') return true;
  }
  return false;
}

// Calls `item(trimmed element)` for each element of a comma-separated header list until it returns true.
template <typename F>
bool AnyListItem(std::string_view header, F item) {
  std::size_t start = 0;
  while (start <= header.size()) {
    std::size_t end = header.find(',', start);
    if (end == std::string_view::npos) end = header.size();
    std::string_view x = header.substr(start, end - start);
    while (!x.empty() && x.front() == ' ') x.remove_prefix(1);
    while (!x.empty() && x.back() == ' ') x.remove_suffix(1);
    if (item(x)) return true;
    start = end + 1;
  }
  return false;
}

bool ETagMatches(std::string_view header, std::string_view etag) {
  return AnyListItem(header, [etag](std::string_view item) {
    if (item.rfind("W/", 0) == 0) item.remove_prefix(2);
    return item == "*" || item == etag;
  });
}

bool ServeStaticFile(const std::string& web_dir, const httplib::Request& req, httplib::Response& res) {
  if (web_dir.empty() || (req.method != "GET" && req.method != "HEAD")) return false;
  if (req.path.empty() || req.path[0] != '/' || req.path.rfind("/api/", 0) == 0) return false;
  std::string relative = req.path == "/" ? "/index.html" : req.path;
  if (relative.back() == '/') relative += "index.html";
  std::string file = web_dir + relative;
  struct stat st {};
  if (!RegularFile(file, &st)) return false;
  const bool accepts_gzip = AcceptsGzip(req.get_header_value("Accept-Encoding"));
  bool gzip = false;
  struct stat gz {};
  if (accepts_gzip && RegularFile(file + ".gz", &gz)) {  // precompressed
    gzip = true;
    st = gz;
  }
  bool gzip_now = !gzip && accepts_gzip && IsScript(relative) && static_cast<std::size_t>(st.st_size) <= kGzipOnTheFlyMax;
  std::string etag = ETagOf(st, gzip || gzip_now);
  res.set_header("ETag", etag);
  res.set_header("Cache-Control", IsContentHashedName(relative) ? kImmutable : kRevalidate);
  res.set_header("Vary", "Accept-Encoding");
  if (ETagMatches(req.get_header_value("If-None-Match"), etag)) {
    res.status = 304;
    return true;
  }
  std::string body;
  if (!ReadFile(gzip ? file + ".gz" : file, &body)) return false;
  if (gzip_now) {
    std::string packed = GzipCompress(body);
    if (!packed.empty()) {
      body = std::move(packed);
      gzip = true;
    } else {
      res.set_header("ETag", ETagOf(st, false));
    }
  }
  if (gzip) res.set_header("Content-Encoding", "gzip");
  res.status = 200;
  res.set_content(std::move(body), StaticContentType(relative));
  return true;
}

}  // namespace fieldtune
