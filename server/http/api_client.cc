// ApiClient over cpp-httplib's client.
#include "server/http/api_client.h"

#include "server/http/http.h"

namespace fieldtune {

struct ApiClient::Impl {
  explicit Impl(const std::string& origin) : client(origin) {}
  httplib::Client client;
  httplib::Headers headers;
};

ApiClient::~ApiClient() = default;

StatusOr<std::unique_ptr<ApiClient>> ApiClient::Create(const std::string& base_url, const std::string& token,
                                                       int timeout_s) {
  constexpr std::string_view kScheme = "http://";
  if (base_url.compare(0, kScheme.size(), kScheme) != 0 || base_url.size() == kScheme.size()) {
    return InvalidArgumentError("--url must be http://HOST[:PORT][/api/v1], not '" + base_url + "'");
  }
  std::size_t path_at = base_url.find('/', kScheme.size());
  std::unique_ptr<ApiClient> c(new ApiClient());
  c->url_ = base_url;
  std::string origin = base_url.substr(0, path_at);
  c->prefix_ = path_at == std::string::npos ? "" : base_url.substr(path_at);
  while (!c->prefix_.empty() && c->prefix_.back() == '/') c->prefix_.pop_back();
  if (c->prefix_.empty()) c->prefix_ = "/api/v1";
  c->impl_ = std::make_unique<Impl>(origin);
  if (!c->impl_->client.is_valid()) return InvalidArgumentError("--url: cannot use '" + base_url + "'");
  c->impl_->client.set_connection_timeout(timeout_s, 0);
  c->impl_->client.set_read_timeout(timeout_s, 0);
  c->impl_->client.set_write_timeout(timeout_s, 0);
  c->impl_->client.set_keep_alive(true);
  c->impl_->client.set_tcp_nodelay(true);
  if (!token.empty()) c->impl_->headers.emplace("Authorization", "Bearer " + token);
  return c;
}

namespace {

StatusOr<ApiReply> ReplyOf(httplib::Result& res, const std::string& what) {
  if (!res) return UnavailableError(what + ": " + httplib::to_string(res.error()));
  ApiReply reply;
  reply.status = res->status;
  reply.body = res->body;
  reply.json = nlohmann::json::parse(res->body, nullptr, false);
  if (reply.json.is_discarded()) reply.json = nullptr;
  return reply;
}

}  // namespace

StatusOr<ApiReply> ApiClient::Post(const std::string& path, const nlohmann::json& body) {
  httplib::Result res = impl_->client.Post((prefix_ + path).c_str(), impl_->headers, body.dump(), "application/json");
  return ReplyOf(res, "POST " + prefix_ + path);
}

StatusOr<ApiReply> ApiClient::Get(const std::string& path) {
  httplib::Result res = impl_->client.Get((prefix_ + path).c_str(), impl_->headers);
  return ReplyOf(res, "GET " + prefix_ + path);
}

}  // namespace fieldtune
