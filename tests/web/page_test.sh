#!/usr/bin/env bash
# The page in a real browser: starts `mcrsim serve` on a free port of localhost, runs page_test.cjs (headless
# Debian chromium driven by playwright-core) against it, and always stops the server.
# Environment: MCRSIM_CLI, MCRSIM_SCENE, MCRSIM_SCREENSHOT, NODE_PATH (the page build's node_modules).
# Exit 77 (skipped) where node, playwright-core, chromium or the bundled page is missing.
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
chromium="${MCRSIM_CHROMIUM:-/usr/bin/chromium}"
skip() { echo "SKIPPED: $1"; exit 77; }
command -v node >/dev/null || skip "node is not installed (apt-get install nodejs npm)"
[ -n "${NODE_PATH:-}" ] && [ -d "${NODE_PATH}/playwright-core" ] || skip "playwright-core is not in the page build's node_modules (node and npm were missing at configure time)"
[ -x "$chromium" ] || skip "$chromium is missing (apt-get install chromium)"
work="$(mktemp -d)"
server_pid=""
cleanup() {
  if [ -n "$server_pid" ]; then kill "$server_pid" 2>/dev/null || true; wait "$server_pid" 2>/dev/null || true; fi
  rm -rf "$work"
}
trap cleanup EXIT
"$MCRSIM_CLI" serve "$MCRSIM_SCENE" --port 0 --record "$work/record" >"$work/serve.log" 2>&1 &
server_pid=$!
url=""
for _ in $(seq 1 300); do
  url="$(grep -o 'http://[0-9.]*:[0-9]*/' "$work/serve.log" || true)"
  [ -n "$url" ] && break
  kill -0 "$server_pid" 2>/dev/null || { cat "$work/serve.log"; echo "mcrsim serve exited"; exit 1; }
  sleep 0.1
done
[ -n "$url" ] || { cat "$work/serve.log"; echo "mcrsim serve did not start"; exit 1; }
curl_status="$(node -e "fetch('$url').then(r => console.log(r.status))")"
[ "$curl_status" = "200" ] || skip "the page was not built (GET / answered $curl_status)"
MCRSIM_URL="$url" MCRSIM_CHROMIUM="$chromium" MCRSIM_PROFILE="$work/profile" node "$here/page_test.cjs"
