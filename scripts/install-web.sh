#!/usr/bin/env bash
# Installs the pinned npm packages of web/ (Plotly, which `fieldtune serve --web web` ships from node_modules/),
# tests/browser/ (playwright-core, driving Debian's /usr/bin/chromium) and tests/contract/ (@redocly/cli, linting
# schema/openapi.yaml) with `npm ci`, only when node_modules
# is missing or was installed from another package-lock.json. Idempotent; quiet when everything is up to date.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
export PLAYWRIGHT_SKIP_BROWSER_DOWNLOAD=1  # never a downloaded browser
for dir in web tests/browser tests/contract; do
  lock="$root/$dir/package-lock.json"
  stamp="$root/$dir/node_modules/.fieldtune-lock.sha256"
  want="$(sha256sum "$lock" | cut -d' ' -f1)"
  if [ -f "$stamp" ] && [ "$(cat "$stamp")" = "$want" ]; then continue; fi
  echo "install-web: npm ci in $dir"
  (cd "$root/$dir" && npm ci --no-audit --no-fund --loglevel=error >/dev/null)
  echo "$want" >"$stamp"
done
