#!/usr/bin/env bash
# Installs the pinned npm packages of web/ (Plotly, which `fieldtune serve --web web` ships from node_modules/)
# and tests/browser/ (playwright-core, driving Debian's /usr/bin/chromium) with `npm ci`, only when node_modules
# is missing or was installed from another package-lock.json. Then web/vendor/: Plotly under a content-hashed name
# (plotly-<sha256 prefix>.min.js, served with Cache-Control: immutable) with its gzip (.gz, served precompressed)
# and assets.json naming it for the analysis page. Idempotent; quiet when everything is up to date.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
export PLAYWRIGHT_SKIP_BROWSER_DOWNLOAD=1  # never a downloaded browser
for dir in web tests/browser; do
  lock="$root/$dir/package-lock.json"
  stamp="$root/$dir/node_modules/.fieldtune-lock.sha256"
  want="$(sha256sum "$lock" | cut -d' ' -f1)"
  if [ -f "$stamp" ] && [ "$(cat "$stamp")" = "$want" ]; then continue; fi
  echo "install-web: npm ci in $dir"
  (cd "$root/$dir" && npm ci --no-audit --no-fund --loglevel=error >/dev/null)
  echo "$want" >"$stamp"
done

# The versioned Plotly: a new build gets a new name, so browsers may keep the old one for ever.
plotly="$root/web/node_modules/plotly.js-dist-min/plotly.min.js"
hash="$(sha256sum "$plotly" | cut -c1-12)"
vendor="$root/web/vendor"
name="plotly-$hash.min.js"
if [ ! -f "$vendor/$name.gz" ] || [ ! -f "$vendor/assets.json" ] || ! grep -q "$name" "$vendor/assets.json"; then
  echo "install-web: web/vendor/$name (+ .gz)"
  rm -rf "$vendor" && mkdir -p "$vendor"
  cp "$plotly" "$vendor/$name"
  gzip -9 -n -c "$plotly" >"$vendor/$name.gz.tmp" && mv "$vendor/$name.gz.tmp" "$vendor/$name.gz"
  printf '{"plotly": "vendor/%s"}\n' "$name" >"$vendor/assets.json"
fi
