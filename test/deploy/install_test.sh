#!/usr/bin/env bash
# `cmake --install` into a temporary prefix (CTest label `systemd`):
#
#   install_test.sh BUILD_DIR SOURCE_DIR
#
# Checks that the programs, units, configuration, QoS, DBC, URDF and gait data are installed;
# that every path the installed units name is below the prefix and exists (none in the build or
# source tree); that the installed units pass `systemd-analyze verify`; that an installed program
# finds its model and gait data in the prefix; that a second install keeps an edited
# configuration; and that `deploy/exo install` has --help and refuses to run when not root.
set -uo pipefail

BUILD=$(cd "${1:?usage: install_test.sh BUILD_DIR SOURCE_DIR}" && pwd)
SRC=$(cd "${2:?usage: install_test.sh BUILD_DIR SOURCE_DIR}" && pwd)
PREFIX=$(mktemp -d /tmp/exo-install-test.XXXXXX)
trap 'rm -rf "$PREFIX"' EXIT
failures=0
fail() {
  echo "FAILED: $*" >&2
  failures=$((failures + 1))
}

cmake --install "$BUILD" --prefix "$PREFIX" >"$PREFIX.log" 2>&1 || {
  cat "$PREFIX.log"
  rm -f "$PREFIX.log"
  echo "FAILED: cmake --install $BUILD --prefix $PREFIX" >&2
  exit 1
}
rm -f "$PREFIX.log"

# What a robot needs, below the prefix.
expected=(
  bin/exo-gateway bin/exo-estimator bin/exo-gait bin/exo-controller bin/exo-learner bin/exo-monitor
  bin/exo-sim-nodes bin/exo-chain bin/exo-sim
  lib/systemd/system/hualex.target lib/systemd/system/hualex-sim.target
  etc/hualex/hualex.env etc/hualex/qos/exo_qos.xml
  share/hualex/qos/exo_qos.xml share/hualex/can/hualex.dbc share/hualex/models/hualex.urdf
  share/hualex/data/normative_gait.csv share/hualex/config/controller.yaml share/doc/hualex/README.md
)
for svc in gateway estimator gait controller learner monitor sim-nodes; do
  expected+=("lib/systemd/system/exo-$svc.service" "etc/hualex/$svc.yaml")
done
expected+=(lib/systemd/system/exo-chain.service)
for f in "${expected[@]}"; do
  [[ -s "$PREFIX/$f" ]] || fail "not installed: $f"
done
for f in "$PREFIX"/bin/exo-*; do
  [[ -x "$f" ]] || fail "not executable: $f"
done
[[ $(find "$PREFIX/lib/systemd/system" -type f | wc -l) -eq 11 ]] \
  || fail "expected 11 units, got: $(ls "$PREFIX/lib/systemd/system")"

# The installed units name the installed tree only.
for unit in "$PREFIX"/lib/systemd/system/*; do
  name=$(basename "$unit")
  if grep -q -e "$BUILD" -e "$SRC" "$unit"; then
    fail "$name names the build or source tree: $(grep -e "$BUILD" -e "$SRC" "$unit" | head -n 2)"
  fi
  # Every absolute path on ExecStart=, EnvironmentFile=, Environment= and Documentation=.
  # (each word, without a leading "-", "file://", "NAME=" or "profile@"; ${STATE_DIRECTORY}/...
  # and the like are systemd's, not paths of the tree).
  paths=$(grep -E '^(ExecStart|EnvironmentFile|Environment|Documentation)=' "$unit" | cut -d= -f2- | tr ' ' '\n' \
    | sed -E 's|^-||; s|^file://||; s|^[A-Z_]+=||; s|^[A-Za-z_]+@/|/|' | grep '^/')
  for p in $paths; do
    # The Discovery Server is Debian's (fastdds-tools); its configuration is ours.
    [[ $name == exo-discovery.service && $p == /usr/bin/fast-discovery-server ]] && continue
    [[ "$p" == "$PREFIX"/* ]] || fail "$name: $p is not below the prefix $PREFIX"
    [[ -e "$p" ]] || fail "$name: $p does not exist"
  done
  case "$name" in
    exo-discovery.service)
      grep -q "^ExecStart=/usr/bin/fast-discovery-server -x exo_discovery_server@$PREFIX/etc/hualex/qos/exo_qos.xml$" "$unit" \
        || fail "$name: ExecStart= does not use the installed QoS file"
      ;;
    *.service)
      grep -q "^ExecStart=$PREFIX/bin/exo-" "$unit" || fail "$name: ExecStart= is not $PREFIX/bin/exo-*"
      grep -q "^Environment=EXO_QOS_FILE=$PREFIX/etc/hualex/qos/exo_qos.xml$" "$unit" \
        || fail "$name: EXO_QOS_FILE is not the installed QoS file"
      ;;
  esac
done
if command -v systemd-analyze >/dev/null; then
  out=$(cd "$PREFIX/lib/systemd/system" && systemd-analyze verify --man=no ./*.service ./*.target 2>&1) \
    || fail "systemd-analyze verify of the installed units: $out"
  [[ -z "$out" ]] || fail "systemd-analyze verify of the installed units says: $out"
fi

# An installed program finds its model and gait data below the prefix (not in the source tree).
if ! out=$(cd / && env -u EXO_DEPLOY_DIR "$PREFIX/bin/exo-sim" run --plant hualex --duration 0.2 --json 2>&1); then
  fail "the installed exo-sim cannot run HUALEX from the prefix: $(echo "$out" | tail -n 3)"
fi

# A second install keeps the operator's configuration (and refreshes the shipped defaults).
echo "# edited by the operator" >>"$PREFIX/etc/hualex/controller.yaml"
cmake --install "$BUILD" --prefix "$PREFIX" >/dev/null 2>&1 || fail "second cmake --install failed"
grep -q "edited by the operator" "$PREFIX/etc/hualex/controller.yaml" || fail "a second install overwrote etc/hualex/controller.yaml"
cmp -s "$SRC/deploy/config/controller.yaml" "$PREFIX/share/hualex/config/controller.yaml" \
  || fail "share/hualex/config/controller.yaml is not the shipped default"

# deploy/exo install: documented, and refused without root.
help=$("$SRC/deploy/exo" install --help 2>&1) || fail "exo install --help failed: $help"
[[ "$help" == *"--prefix"* ]] || fail "exo install --help does not document --prefix: $help"
if [[ $(id -u) -eq 0 ]] && command -v setpriv >/dev/null; then
  out=$(setpriv --reuid=65534 --regid=65534 --clear-groups "$SRC/deploy/exo" install --prefix "$PREFIX/x" 2>&1)
  rc=$?
  [[ $rc -ne 0 ]] || fail "exo install as uid 65534 succeeded"
  [[ "$out" == *"needs root"* ]] || fail "exo install as uid 65534 did not say it needs root: $out"
  [[ ! -e "$PREFIX/x" ]] || fail "exo install as uid 65534 wrote to the prefix"
fi

if [[ $failures -gt 0 ]]; then
  echo "$failures check(s) failed" >&2
  exit 1
fi
echo "PASSED: installed into $PREFIX: $(find "$PREFIX" -type f | wc -l) files, units name only the prefix"
