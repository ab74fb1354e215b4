#!/usr/bin/env bash
# The learner on "another machine" through a Fast DDS Discovery Server (CTest label `systemd`):
#
#   discovery_server_test.sh BUILD_DIR SOURCE_DIR
#
# Runs `exo-demo --learner-netns --discovery-server` (1-DOF, 15 s, DDS domain 182): the learner in
# its own network namespace behind a veth pair, every service a client (participant profile
# exo_discovery_client) of the Discovery Server on the host end of the veth, UDP only, no initial
# peers and no multicast, so the server is the only way the participants can meet. Asserts that
# every process (the server included) ends cleanly, the controller ran learned policies and the
# monitor received the controller's transition batches; and, as a control, that the learner finds
# nobody when the server's address is wrong (the same run for 8 s: no policy ever arrives).
# Skipped (exit 77) where network namespaces cannot be made or fast-discovery-server is missing.
set -uo pipefail

BUILD=$(cd "${1:?usage: discovery_server_test.sh BUILD_DIR SOURCE_DIR}" && pwd)
SRC=$(cd "${2:?usage: discovery_server_test.sh BUILD_DIR SOURCE_DIR}" && pwd)
readonly DOMAIN=182
# skip, fail
source "$(dirname "${BASH_SOURCE[0]}")/../support/shell_test_lib.sh"

[[ $(id -u) -eq 0 ]] || skip "needs root (network namespaces)"
"$SRC/deploy/exo-netns" check || skip "cannot create network namespaces with veth here"
command -v fast-discovery-server >/dev/null || skip "fast-discovery-server missing (Debian package fastdds-tools)"
command -v jq >/dev/null || skip "jq missing"

OUT="$BUILD/test-output/discovery-server"
rm -rf "$OUT"
"$SRC/deploy/exo-demo" --build-dir "$BUILD" --plant 1dof --duration 15 --learner-netns --discovery-server --insecure \
  --domain $DOMAIN --out "$OUT" >"$OUT.stdout" 2>&1
rc=$?
cat "$OUT.stdout"
[[ $rc -eq 0 ]] || fail "exo-demo --learner-netns --discovery-server exited $rc (logs: $OUT/logs)"
grep -q "discovery through the Discovery Server at 10\.213\." "$OUT.stdout" \
  || fail "the demo did not use a Discovery Server on the veth"
s="$OUT/summary.json"
bad=$(jq -r '[.processes | to_entries[] | select(.value != 0) | .key] | join(" ")' "$s")
[[ -z "$bad" ]] || fail "processes failed: $bad"
[[ $(jq -r '.processes["exo-discovery"]' "$s") == 0 ]] || fail "the Discovery Server did not run"
jq -e '.policy_version_last > 10 and .policy_source_last == "learned"' "$s" >/dev/null \
  || fail "the controller ran no learned policy: $(jq -c '{policy_version_last, policy_source_last}' "$s")"
jq -e '.messages_received.transition_batch > 50' "$s" >/dev/null \
  || fail "the monitor received too few transition batches: $(jq -c .messages_received "$s")"
echo "learned through the Discovery Server: policy version $(jq .policy_version_last "$s"), $(jq .messages_received.transition_batch "$s") transition batches"

# Control: the same cluster whose clients look for the server at a port where none listens.
# (EXO_DEMO_DISCOVERY_CLIENT_PORT is read by exo-demo for this purpose only.)
OUT2="$BUILD/test-output/discovery-server-absent"
rm -rf "$OUT2"
EXO_DEMO_DISCOVERY_CLIENT_PORT=1 "$SRC/deploy/exo-demo" --build-dir "$BUILD" --plant 1dof --duration 8 \
  --learner-netns --discovery-server --insecure --keep-going --domain $DOMAIN --out "$OUT2" >"$OUT2.stdout" 2>&1
version=$(jq -r '.policy_version_last // 0' "$OUT2/summary.json" 2>/dev/null || echo missing)
[[ "$version" == 0 || "$version" == null ]] \
  || fail "without a reachable Discovery Server the controller still got policy version $version: discovery went another way"
echo "control: clients pointed at no server: no policy arrived (policy version ${version})"
echo PASSED
