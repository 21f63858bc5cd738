// POST /admin/backup: an online backup of the database into the server's backup folder.
#include <string>

#include "server/codec/json_request.h"
#include "server/http/routes.h"

namespace fieldtune {

Outcome HandleCreateBackup(Context& ctx) {
  // No body, or an empty object: the folder and the file name are the server's, so a client cannot choose a path.
  if (!ctx.req.body.empty()) {
    nlohmann::json body;
    if (auto p = ReadJsonBody(ctx, &body)) return p;
    JsonReader r(body, "");
    if (!r.Finish()) return r.problem();
  }
  if (ctx.app.backup_dir.empty()) {
    return Problem{ProblemKind::kUnavailable, "backups are off on this server (serve --backup-dir)", "", nullptr};
  }
  StatusOr<BackupInfo> info = ctx.app.store->Backup(ctx.app.backup_dir, ctx.who.name);
  if (!info.ok()) return ProblemFromStatus(info.status());
  return ReplyJson(ctx, 201,
                   {{"file", info->file}, {"bytes", info->bytes}, {"sha256", info->sha256},
                    {"studies", info->studies}, {"trials", info->trials}, {"created_at", info->created_at}});
}

}  // namespace fieldtune
