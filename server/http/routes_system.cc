// GET /health, GET /metrics, GET /openapi.yaml, POST/GET /tokens.
#include <string>

#include "schema/embedded.h"
#include "server/base/version.h"
#include "server/codec/json_request.h"
#include "server/http/routes.h"

namespace fieldtune {

Outcome HandleHealth(Context& ctx) {
  ctx.res.set_content(std::string("{\"status\":\"ok\",\"version\":\"") + Version() + "\"}", kJsonContentType);
  return std::nullopt;
}

Outcome HandleMetrics(Context& ctx) {
  StoreStats stats = ctx.app.store->Stats();
  ctx.res.set_content(ctx.app.metrics->Render(stats.trials_written, stats.commits),
                      "text/plain; version=0.0.4; charset=utf-8");
  return std::nullopt;
}

Outcome HandleOpenApi(Context& ctx) {
  std::string_view yaml = schema::OpenApiYaml();
  ctx.res.set_content(yaml.data(), yaml.size(), "application/yaml");
  return std::nullopt;
}

Outcome HandleCreateToken(Context& ctx) {
  nlohmann::json body;
  if (auto p = ReadJsonBody(ctx, &body)) return p;
  JsonReader r(body, "");
  std::string name, role_name;
  r.String("name", &name, true, 100);
  r.String("role", &role_name, true, 10);
  if (!r.Finish()) return r.problem();
  std::optional<Role> role = ParseRole(role_name);
  if (!role) return Problem{ProblemKind::kInvalidValue, "role must be admin, field or read", "/role", nullptr};
  if (name.empty()) return Problem{ProblemKind::kInvalidValue, "name must not be empty", "/name", nullptr};
  StatusOr<std::string> secret = Auth::NewSecret();
  if (!secret.ok()) return ProblemFromStatus(secret.status());
  Sha256Digest hash = Sha256(*secret);
  StatusOr<TokenRecord> record = ctx.app.store->CreateToken(name, role_name, hash, ctx.who.name);
  if (!record.ok()) return ProblemFromStatus(record.status());
  ctx.app.auth->Add(name, *role, hash);
  // The secret is returned once, here, and never again.
  return ReplyJson(ctx, 201,
                   {{"id", record->id}, {"name", name}, {"role", role_name}, {"token", *secret},
                    {"created_at", record->created_at}});
}

Outcome HandleListTokens(Context& ctx) {
  StatusOr<std::vector<TokenRecord>> tokens = ctx.app.store->ListTokens();
  if (!tokens.ok()) return ProblemFromStatus(tokens.status());
  nlohmann::json out = nlohmann::json::array();
  for (const TokenRecord& t : *tokens) {
    out.push_back({{"id", t.id}, {"name", t.name}, {"role", t.role}, {"created_at", t.created_at}});
  }
  return ReplyJson(ctx, 200, {{"tokens", out}});
}

}  // namespace fieldtune
