// GET /health, GET /metrics, GET /openapi.yaml, GET /me, POST/GET /tokens.
#include <string>

#include "schema/embedded.h"
#include "server/base/version.h"
#include "server/codec/json_request.h"
#include "server/http/paging.h"
#include "server/http/routes.h"
#include "server/store/fault_vfs.h"

namespace fieldtune {

// 200 with status "ok", or "degraded" while the latest write failed for the storage's sake (disk full, I/O error):
// the server still answers reads, and recovers by itself with the next write that commits. Says nothing more
// (anonymous route): the kind of failure is in /metrics.
Outcome HandleHealth(Context& ctx) {
  StoreStats stats = ctx.app.store->Stats();
  nlohmann::json body = {{"status", stats.degraded ? "degraded" : "ok"}, {"version", Version()}};
  if (FaultVfsRegistered()) body["fault_injection"] = true;  // a test server (serve --fault-vfs)
  return ReplyJson(ctx, 200, body);
}

Outcome HandleMetrics(Context& ctx) {
  StoreStats stats = ctx.app.store->Stats();
  StorageMetrics storage;
  storage.write_failures_full = stats.write_failures_full;
  storage.write_failures_io = stats.write_failures_io;
  storage.write_failures_other = stats.write_failures_other;
  storage.checkpoint_failures = stats.checkpoint_failures;
  storage.degraded = stats.degraded;
  if (FaultVfsRegistered()) {
    FaultVfsCounts faults = FaultVfsCountsNow();
    storage.fault_vfs = true;
    storage.injected_write = faults.write_faults;
    storage.injected_sync = faults.sync_faults;
    storage.injected_read = faults.read_faults;
    storage.injected_cap = faults.cap_faults;
  }
  QueueMetrics queue{stats.claims, stats.lease_expiries, stats.active_leases};
  ctx.res.set_content(ctx.app.metrics->Render(stats.trials_written, stats.commits) + RenderStorageMetrics(storage) +
                          RenderQueueMetrics(queue),
                      "text/plain; version=0.0.4; charset=utf-8");
  return std::nullopt;
}

Outcome HandleOpenApi(Context& ctx) {
  std::string_view yaml = schema::OpenApiYaml();
  ctx.res.set_content(yaml.data(), yaml.size(), "application/yaml");
  return std::nullopt;
}

// The token's own name and role, so the dashboard shows "signed in as" and hides what the role may not do. With
// --open-reads and no token: the anonymous principal.
Outcome HandleMe(Context& ctx) {
  return ReplyJson(ctx, 200, {{"name", ctx.who.name}, {"role", RoleName(ctx.who.role)}});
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
  PageRequest page;
  if (auto p = ParsePage(ctx, "tokens", &page)) return p;
  StatusOr<std::vector<TokenRecord>> tokens = ctx.app.store->ListTokens();
  if (!tokens.ok()) return ProblemFromStatus(tokens.status());
  std::vector<std::int64_t> ids;  // in id order
  for (const TokenRecord& t : *tokens) ids.push_back(t.id);
  std::size_t first = 0, last = 0;
  std::string next = CutPage(page, "tokens", ids, &first, &last);
  nlohmann::json out = nlohmann::json::array();
  for (std::size_t i = first; i < last; ++i) {
    const TokenRecord& t = (*tokens)[i];
    out.push_back({{"id", t.id}, {"name", t.name}, {"role", t.role}, {"created_at", t.created_at}});
  }
  return ReplyJson(ctx, 200, {{"tokens", out}, {"next_page_token", next}});
}

}  // namespace fieldtune
