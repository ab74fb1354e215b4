#!/usr/bin/env bash
# The monitor's live page in a real browser (CTest label `browser`):
#
#   live_page_browser_test.sh BUILD_DIR SOURCE_DIR
#
# Runs `exo-demo --plant 1dof --duration 24 --no-rt --http 127.0.0.1:PORT` (DDS domain 193, a
# free loopback port; without SCHED_FIFO, which on 2 cores starves the browser for seconds) and, while it runs, opens the page in headless Chromium (--dump-dom after the
# page's own script has polled /api/live; Chromium runs as root only with --no-sandbox). Asserts:
#   - the page is filled by its script (the update counter > 0, "live") and the numbers move
#     between two reads: run time, SimTruth samples scored, joint commands;
#   - each service's liveliness: the chain, the learner and the simulated nodes are live in the
#     middle of the run; exo-gait, which has nothing to classify on the 1-DOF rig and exits, is not;
#   - the page after the run (the demo's --http-linger 8: the monitor serves its final page 8 s
#     longer) says so and equals summary.json exactly: the joint, SimTruth samples, joint
#     commands, policy version, controller rate, mean CAN bus load, RMS interaction torque and
#     nMSE (data-value holds the full-precision number the page got; the text is rounded);
#   - a screenshot of the page (test-output/live-page/live_page.png) is a PNG of the window size.
# Skipped (exit 77, reason printed) when Chromium is missing or cannot start here.
set -uo pipefail

BUILD=$(cd "${1:?usage: live_page_browser_test.sh BUILD_DIR SOURCE_DIR}" && pwd)
SRC=$(cd "${2:?usage: live_page_browser_test.sh BUILD_DIR SOURCE_DIR}" && pwd)
readonly DOMAIN=193 DURATION=24
# skip, fail
source "$(dirname "${BASH_SOURCE[0]}")/../../support/shell_test_lib.sh"

OUT="$BUILD/test-output/live-page"
rm -rf "$OUT"
mkdir -p "$OUT" || fail "cannot create $OUT"
command -v jq >/dev/null || skip "jq missing"
# EXO_CHROMIUM: another browser binary (or a missing one, to see the skip).
CHROMIUM=${EXO_CHROMIUM:-$(command -v chromium || command -v chromium-browser || true)}
[[ -z "$CHROMIUM" || -x "$CHROMIUM" ]] || skip "EXO_CHROMIUM=$CHROMIUM is not an executable"

[[ -n "$CHROMIUM" ]] || skip "chromium is not installed (Debian package chromium; deploy/exo setup installs it)"
BROWSER=("$CHROMIUM" --headless --disable-gpu --no-first-run --disable-extensions
  --user-data-dir="$OUT/chromium-profile" --window-size=1280,960)
[[ $(id -u) -eq 0 ]] && BROWSER+=(--no-sandbox)  # Chromium refuses to run as root with its sandbox
if ! timeout -k 5 60 "${BROWSER[@]}" --dump-dom "data:text/html,<p id=probe>ok</p>" >"$OUT/probe.html" 2>"$OUT/probe.err" \
  || ! grep -q 'id="probe"' "$OUT/probe.html"; then
  skip "chromium cannot start here: $(tail -n 3 "$OUT/probe.err" | tr '\n' ' ')"
fi

# A free loopback port (bound, read, released; the monitor binds it a moment later).
PORT=$(python3 -c 'import socket; s = socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])' 2>/dev/null \
  || echo $((20000 + DOMAIN)))
URL="http://127.0.0.1:$PORT/"

"$SRC/deploy/exo-demo" --build-dir "$BUILD" --plant 1dof --duration $DURATION --domain $DOMAIN \
  --no-rt --out "$OUT/demo" --http "127.0.0.1:$PORT" --http-linger 8 >"$OUT/demo.stdout" 2>&1 &
demo=$!
trap 'kill -TERM $demo 2>/dev/null; wait $demo 2>/dev/null' EXIT

# The page as the browser shows it after its script ran for a while (virtual time runs on while
# the fetches of /api/live are answered).
read_page() {  # FILE
  local start=$SECONDS rc=0
  timeout -k 5 60 "${BROWSER[@]}" --virtual-time-budget=2500 --dump-dom "$URL" >"$1" 2>>"$OUT/chromium.err" || rc=$?
  echo "read $(basename "$1"): $((SECONDS - start)) s, exit $rc, $(wc -c <"$1") bytes"
  return $rc
}
# The full-precision value behind an element of the page ('' when absent or unknown).
value() {  # FILE ID
  grep -o "id=\"$2\" data-value=\"[^\"]*\"" "$1" | head -n 1 | sed 's/.*data-value="\([^"]*\)"/\1/'
}
updates() { local u; u=$(value "$1" updates); echo "${u:-0}"; }

for _ in $(seq $((2 * $(scaled 30)))); do
  grep -q "live page at" "$OUT/demo/logs/exo-monitor.log" 2>/dev/null && break
  kill -0 $demo 2>/dev/null || break
  sleep 0.5
done
grep -q "exo-demo: live page at $URL" "$OUT/demo.stdout" || fail "the demo did not print the page's address: $(cat "$OUT/demo.stdout")"
sleep 5  # the simulated nodes start 2 s after the services; let the numbers begin

read_page "$OUT/first.html" || fail "chromium could not read $URL: $(tail -n 3 "$OUT/chromium.err")"
sleep 2
read_page "$OUT/second.html" || fail "chromium could not read $URL the second time"
timeout -k 5 60 "${BROWSER[@]}" --virtual-time-budget=2500 --hide-scrollbars --screenshot="$OUT/live_page.png" "$URL" \
  >/dev/null 2>>"$OUT/chromium.err" || fail "chromium could not take a screenshot of $URL"

for page in first second; do
  f="$OUT/$page.html"
  [[ $(updates "$f") -ge 1 ]] || fail "the $page read shows no update from /api/live (script did not run?): $(head -c 2000 "$f")"
  grep -q 'id="connection" class="ok">live<' "$f" || grep -q 'id="connection"[^>]*>live<' "$f" \
    || fail "the $page read does not say live"
done
for id in time_s sim_truth_samples joint_commands; do
  a=$(value "$OUT/first.html" $id)
  b=$(value "$OUT/second.html" $id)
  [[ -n "$a" && -n "$b" ]] || fail "$id missing on the page (first '$a', second '$b')"
  jq -en --argjson a "$a" --argjson b "$b" '$b > $a' >/dev/null \
    || fail "$id did not change between the two reads: $a then $b"
  echo "changed between reads: $id $a -> $b"
done
for service in exo-sim-nodes exo-gateway exo-estimator exo-controller exo-learner; do
  [[ $(value "$OUT/second.html" "alive_$service") == true ]] || fail "$service is not live on the page"
done
[[ $(value "$OUT/second.html" alive_exo-gait) == false ]] || fail "exo-gait (gone on the 1-DOF rig) is shown live"
grep -q 'id="controller_rate_hz" data-value="[^"]*">[0-9.]* Hz<' "$OUT/second.html" \
  || fail "the controller rate is not shown rounded with its unit"
grep -q 'id="rms_interaction_torque_nm_rig_joint" data-value="[^"]*">[-0-9.e]* N m<' "$OUT/second.html" \
  || fail "the RMS interaction torque is not shown with its unit"

# Read again until the demo stops the monitor; the first read of the final page is compared.
final=""
i=0
while kill -0 $demo 2>/dev/null; do
  i=$((i + 1))
  if read_page "$OUT/late_$i.html" && [[ $(value "$OUT/late_$i.html" final) == true ]]; then
    final="$OUT/late_$i.html"
    break
  fi
  sleep 0.2
done
wait $demo
rc=$?
trap - EXIT
cat "$OUT/demo.stdout"
[[ $rc -eq 0 ]] || fail "exo-demo exited $rc (logs: $OUT/demo/logs)"
[[ -n "$final" ]] || fail "no read of the final page (the monitor serves it 8 s after the run)"
s="$OUT/demo/summary.json"
[[ -f "$s" ]] || fail "no summary.json"
grep -q 'id="final" data-value="true">run ended' "$final" || fail "the final page does not say the run ended"
grep -q '<td>rig_joint</td>' "$final" || fail "the page does not list the joint rig_joint"
jq -e '.joints == ["rig_joint"]' "$s" >/dev/null || fail "summary.json joints: $(jq -c .joints "$s")"
same() {  # PAGE_ID JQ_PATH: the page's value equals summary.json's (both full-precision doubles)
  local page
  page=$(value "$final" "$1")
  [[ -n "$page" ]] || fail "$1 missing on the final page"
  jq -e --argjson p "$page" "$2 == \$p" "$s" >/dev/null \
    || fail "$1: page $page, summary.json $2 = $(jq "$2" "$s")"
  echo "final page = summary.json: $1 $page"
}
same sim_truth_samples .sim_truth_samples
same joint_commands .joint_commands
same policy_version_last .policy_version_last
same controller_rate_hz .controller_rate_hz
same bus_load_percent .bus_load_percent
same deadline_misses .deadline_misses
same rms_interaction_torque_nm_rig_joint .rms_interaction_torque_nm.rig_joint
same nmse_rig_joint .nmse.rig_joint
same can_frames_rejected .can_frames_rejected

# The screenshot: a PNG of the window's size (1280 x 960).
[[ $(head -c 8 "$OUT/live_page.png" | od -An -tx1 | tr -d ' \n') == 89504e470d0a1a0a ]] || fail "the screenshot is not a PNG"
size=$(od -An -tu1 -j16 -N8 "$OUT/live_page.png" | awk '{ printf "%d %d", $1 * 16777216 + $2 * 65536 + $3 * 256 + $4, $5 * 16777216 + $6 * 65536 + $7 * 256 + $8 }')
[[ "$size" == "1280 960" ]] || fail "the screenshot is $size, not 1280 960"
echo "live page: numbers change between reads and match summary.json; screenshot $OUT/live_page.png"
