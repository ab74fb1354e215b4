#!/usr/bin/env bash
# The simulated cluster under a real systemd (CTest label `systemd`).
#
#   systemd_cluster_test.sh BUILD_DIR SOURCE_DIR
#
# systemd is not PID 1 on these machines, so the test boots a systemd *user manager* of root for
# itself: a private PID + mount namespace (unshare --pid --fork --mount --mount-proc) whose first
# process is this script again (--inside); it mounts its own /run and /dev/shm, starts
# `/lib/systemd/systemd --user` with HOME in the build tree, links the build tree's units
# (BUILD_DIR/systemd) into it, and drives it with `systemctl --user`. When the script ends, the
# namespace's PID 1 ends, and the kernel kills everything in it: no process, mount or shared-memory
# segment survives the test, whatever happened. (A system instance as PID 1 of the namespace would
# boot every unit of the host's /etc and /lib; the user manager runs only what it is told.)
#
# What differs from the real system, and why (the test-only drop-in, <unit>.d/test.conf):
#   - EnvironmentFile= a test env file: DDS domain 181, the CAN bus udp://239.0.0.1:47181 (no
#     AF_CAN here), short learner checkpoint and monitor plot periods. The units' own ExecStart=
#     is unchanged: it appends $EXO_ARGS $EXO_<NAME>_ARGS, the shipped way to override options.
#   - StandardOutput=/StandardError= files in the test's logs/ (no journald in the namespace).
#   - ProtectHome=no: in a user manager, ProtectHome= makes the service fail at namespace set-up
#     (status 226/NAMESPACE, seen with systemd 252), since $XDG_RUNTIME_DIR is below /run/user.
#   - ProtectKernelTunables=no, ProtectKernelLogs=no: either line alone makes even a bare
#     `ExecStart=/bin/sleep 30` unit fail with 226/NAMESPACE under this user manager on these VMs
#     (kernel 6.18 without /proc/kcore, systemd 252); the cause was not found. So the test does
#     not show that these two work; the README says so.
#   - Environment=EXO_SECURITY_DIR= a copy of the build tree's DDS-Security credentials with the
#     keys readable by all: the units hand each service its role's files with LoadCredential=,
#     and the user manager sets $CREDENTIALS_DIRECTORY, but that directory belongs to the manager
#     (root) and the dynamic user cannot open it (seen with systemd 252; the system manager gives
#     it to the service's user), and the credential mounts it leaves make a later unit's namespace
#     set-up fail (exo-discovery: 226/NAMESPACE). So the drop-in empties LoadCredential= and this
#     test does not show LoadCredential= at work.
#   The dynamic user (DynamicUser=yes, User=hualex) works in root's user manager; its state and
#   logs directories are below ~/.config (user mode) instead of /var/lib and /var/log.
#
# Asserted (timings are margins for a shared 2-core machine, not goals):
#   1. readiness: every service is Type=notify and becomes active only once it sent READY=1: with
#      --notify-systemd false the same unit stays "activating" and fails with Result=timeout;
#      with it, each service gets active with the STATUS= text it sent along with READY=1.
#   2. the cluster runs: the controller commands and receives learned policies, as the dynamic
#      user (not root), SCHED_FIFO 50 where `chrt -f 1 true` works (else it warned).
#   3. watchdog: SIGSTOP the controller: systemd reports a watchdog timeout, kills it and starts a
#      new one (Result=watchdog); the kill comes within WatchdogSec (2 s) + TimeoutAbortSec (2 s)
#      + 6 s margin and not before 0.8 s (the last ping may precede SIGSTOP by up to 1.1 s); the
#      others keep running (same PIDs) and the new controller commands.
#   4. Restart=on-failure: kill -9 the estimator: a new one is active within 20 s.
#   5. stop: `systemctl stop hualex-sim.target` stops all seven cleanly (inactive, not failed, each
#      logged its own clean stop),
#      nodes and gateway first, monitor last; the learner's checkpoint resumes (the learner logs
#      "resumed from checkpoint"), the monitor's summary.json, CSV and PNG files are complete.
#   6. start limit: a gateway that fails at once (CAN interface missing, exit 1) is restarted at
#      most StartLimitBurst times and then stays failed (systemd 252 keeps Result=exit-code); a
#      bad option (exit 2) is not restarted at all (RestartPreventExitStatus=2).
#   7. exo-discovery.service runs fast-discovery-server sandboxed (not as root), listening on
#      the shipped profile's 127.0.0.1:11811, and stops cleanly.
# Skipped (exit 77, CTest SKIP_RETURN_CODE) with the reason where the namespace or systemd cannot
# be had. Runs under `flock /tmp/exo-cluster.lock` (CMake), DDS domain 181, CAN port 47181.
set -uo pipefail

readonly DOMAIN=181
readonly CAN_BUS="udp://239.0.0.1:$((47000 + DOMAIN))"
readonly SERVICES=(exo-monitor exo-learner exo-controller exo-estimator exo-gait exo-gateway exo-sim-nodes)

# skip, fail
source "$(dirname "${BASH_SOURCE[0]}")/../support/shell_test_lib.sh"
log() { echo "[$(date +%T.%N | cut -c1-12)] $*"; }

# ---------------------------------------------------------------------------------------------
# Outside: preconditions, then the namespace.
if [[ "${1:-}" != --inside ]]; then
  BUILD=${1:?usage: systemd_cluster_test.sh BUILD_DIR SOURCE_DIR}
  SRC=${2:?usage: systemd_cluster_test.sh BUILD_DIR SOURCE_DIR}
  BUILD=$(cd "$BUILD" && pwd)
  # DynamicUser= implies a private /tmp that no drop-in can turn off: the units cannot start
  # executables of a build tree below /tmp or /var/tmp (203/EXEC).
  case "$BUILD/" in
    /tmp/* | /var/tmp/*) skip "the build tree $BUILD is below /tmp, which the units' DynamicUser= hides (implied PrivateTmp=yes): build elsewhere to run this test" ;;
  esac
  [[ $(id -u) -eq 0 ]] || skip "needs root: a private PID + mount namespace and a systemd user manager of root"
  [[ -x /lib/systemd/systemd ]] || skip "/lib/systemd/systemd not installed (Debian package systemd)"
  command -v unshare >/dev/null || skip "unshare (util-linux) not installed"
  command -v jq >/dev/null || skip "jq not installed (deploy/exo setup installs it)"
  unshare --pid --fork --mount --mount-proc true 2>/dev/null \
    || skip "private PID + mount namespaces are not permitted here (unshare --pid --fork --mount --mount-proc failed)"
  for exe in "${SERVICES[@]}"; do
    [[ -x "$BUILD/bin/$exe" ]] || fail "$BUILD/bin/$exe not built"
  done
  [[ -f "$BUILD/systemd/hualex-sim.target" ]] || fail "$BUILD/systemd has no units (configure the build)"
  # The user manager creates cgroups (init.scope, app.slice...) in the host's hierarchies, which
  # are not namespaced here; those it leaves behind empty are removed afterwards.
  cgroup_roots=()
  for root in /sys/fs/cgroup/systemd /sys/fs/cgroup/unified /sys/fs/cgroup; do
    [[ -d "$root" && -w "$root" ]] && cgroup_roots+=("$root")
  done
  before=$(find "${cgroup_roots[@]}" -mindepth 1 -maxdepth 3 -type d 2>/dev/null | sort)
  unshare --pid --fork --mount --mount-proc --propagation private "$0" --inside "$BUILD" "$SRC"
  rc=$?
  after=$(find "${cgroup_roots[@]}" -mindepth 1 -maxdepth 3 -type d 2>/dev/null | sort)
  comm -13 <(echo "$before") <(echo "$after") | sort -r | while read -r dir; do
    [[ -n "$dir" ]] && rmdir "$dir" 2>/dev/null
  done
  exit $rc
fi

# ---------------------------------------------------------------------------------------------
# Inside: PID 1 of a private PID namespace with a private mount namespace.
BUILD=$2
SRC=$3
W="$BUILD/test-output/systemd"
rm -rf "$W"
mkdir -p "$W/logs" "$W/home/.config/systemd/user" || fail "cannot create $W"
U="$W/home/.config/systemd/user"
MANAGER_LOG="$W/logs/systemd-user-manager.log"

mount -t tmpfs -o mode=755 tmpfs /run || fail "cannot mount a private /run"
mount -t tmpfs -o mode=1777 tmpfs /dev/shm || fail "cannot mount a private /dev/shm"
mkdir -p /run/systemd/system /run/user/0
chmod 755 /run/user/0
export HOME="$W/home" XDG_RUNTIME_DIR=/run/user/0 XDG_CONFIG_HOME="$W/home/.config"
unset DBUS_SESSION_BUS_ADDRESS NOTIFY_SOCKET

on_exit() {
  local rc=$?
  if [[ $rc -ne 0 && $rc -ne 77 ]]; then
    echo "---- units"
    systemctl --user list-units --all --no-pager 'exo-*' 'hualex*' 2>&1 | head -20
    systemctl --user status --no-pager -n 0 'exo-*' 2>&1 | grep -E '^[●×○] |Process:|Main PID:|Active:'
    for f in "$W"/logs/*.log; do
      echo "---- $(basename "$f") (last lines)"
      tail -n 15 "$f"
    done
  fi
  systemctl --user exit >/dev/null 2>&1
  for _ in $(seq 50); do kill -0 "${MANAGER:-0}" 2>/dev/null || break; sleep 0.1; done
  # Leaving: as PID 1 of the namespace, everything still in it is killed with this script.
  exit $rc
}
trap on_exit EXIT

SYSTEMD_LOG_TARGET=console SYSTEMD_LOG_LEVEL=info /lib/systemd/systemd --user >"$MANAGER_LOG" 2>&1 &
MANAGER=$!
manager_state=""
for _ in $(seq 100); do
  manager_state=$(systemctl --user is-system-running 2>/dev/null)
  [[ "$manager_state" == running || "$manager_state" == degraded ]] && break
  kill -0 $MANAGER 2>/dev/null || break
  sleep 0.1
done
[[ "$manager_state" == running || "$manager_state" == degraded ]] \
  || skip "the systemd user manager does not run here (state '$manager_state'): $(tail -n 3 "$MANAGER_LOG")"
# The dynamic user's processes notify through this socket.
chmod 0777 /run/user/0/systemd/notify || fail "no notify socket"
log "systemd user manager $MANAGER running ($(systemctl --user --version | head -n 1))"

# Units: the build tree's, linked; the test's drop-in per service.
# DDS-Security: a copy of the build tree's credentials the dynamic user can read (see the header).
rm -rf "$W/security"
cp -r "$BUILD/security" "$W/security" || fail "no DDS-Security credentials in $BUILD/security"
chmod -R a+rX "$W/security"
# ... and the directories above it traversable (a test may have made test-output/ under umask 077).
chmod a+x "$BUILD" "$BUILD/test-output" "$W"
cat >"$W/test.env" <<EOF
EXO_ARGS=--domain $DOMAIN
EXO_GATEWAY_ARGS=--can-bus $CAN_BUS
EXO_SIM_NODES_ARGS=--can-bus $CAN_BUS
EXO_LEARNER_ARGS=--checkpoint-period-s 2
EXO_MONITOR_ARGS=--plot-period-s 5
EOF
# In a sanitizer tree the services are instrumented too: their runtime options (set by deploy/exo:
# suppressions, the Fast DDS type-mismatch check off) must reach them, and systemd starts them
# with an environment of its own. Except the leak check: LeakSanitizer stops the process's threads
# with ptrace, which the units' system call filter refuses (a fatal LSan error and exit 1 at every
# stop, measured 2026-12-23); the same binaries' leaks are checked by the process tests, which
# run them outside systemd. The units' sandbox is what this test checks, so it stays as shipped.
for var in ASAN_OPTIONS LSAN_OPTIONS UBSAN_OPTIONS TSAN_OPTIONS; do
  if [[ -n "${!var:-}" ]]; then echo "$var=${!var}" >>"$W/test.env"; fi
done
if [[ -n "${ASAN_OPTIONS:-}" ]]; then
  sed -i 's/^ASAN_OPTIONS=.*/&:detect_leaks=0/' "$W/test.env"
fi
for unit in "$BUILD"/systemd/*.service "$BUILD"/systemd/*.target; do
  systemctl --user link "$unit" >/dev/null 2>&1 || fail "systemctl --user link $unit failed"
done
for svc in "${SERVICES[@]}" exo-discovery; do
  mkdir -p "$U/$svc.service.d"
  cat >"$U/$svc.service.d/test.conf" <<EOF
[Service]
EnvironmentFile=$W/test.env
StandardOutput=append:$W/logs/$svc.log
StandardError=inherit
ProtectHome=no
ProtectKernelTunables=no
ProtectKernelLogs=no
EOF
  [[ $svc == exo-discovery ]] || printf 'Environment=EXO_SECURITY_DIR=%s\nLoadCredential=\n' "$W/security" >>"$U/$svc.service.d/test.conf"
done
systemctl --user daemon-reload || fail "daemon-reload failed"

prop() { systemctl --user show -P "$2" "$1.service"; }
wait_for() {  # SECONDS DESCRIPTION 'CONDITION': evaluates CONDITION every 0.2 s
  local limit what=$2 condition=$3
  limit=$(scaled "$1")
  local end=$((SECONDS + limit))
  while ! eval "$condition"; do
    [[ $SECONDS -ge $end ]] && fail "$what: not within $limit s"
    sleep 0.2
  done
}
is_active() { [[ $(prop "$1" ActiveState) == active ]]; }
status_number() {  # UNIT WORD: the number after WORD in the unit's StatusText (0 if none)
  local text
  text=$(prop "$1" StatusText)
  [[ "$text" =~ $2\ v?([0-9]+) ]] && echo "${BASH_REMATCH[1]}" || echo 0
}

# --- 1. readiness ------------------------------------------------------------------------------
log "1. readiness: exo-gait with --notify-systemd false must never become active"
echo "EXO_GAIT_ARGS=--notify-systemd false" >"$W/silent.env"
cat >"$U/exo-gait.service.d/zz-silent.conf" <<EOF
[Service]
EnvironmentFile=$W/silent.env
TimeoutStartSec=4
Restart=no
EOF
systemctl --user daemon-reload
systemctl --user start --no-block exo-gait.service
sleep 2
state=$(prop exo-gait ActiveState)/$(prop exo-gait SubState)
pid=$(prop exo-gait MainPID)
[[ "$state" == activating/start && "$pid" -gt 0 ]] && kill -0 "$pid" \
  || fail "a service that does not send READY=1 should be activating with a live process (got $state, pid $pid)"
tr '\0' ' ' <"/proc/$pid/cmdline" | grep -q -- "--notify-systemd false" \
  || fail "exo-gait does not run with --notify-systemd false: $(tr '\0' ' ' <"/proc/$pid/cmdline")"
wait_for 10 "exo-gait without READY=1 fails its start" 'test "$(prop exo-gait ActiveState)" = failed'
[[ $(prop exo-gait Result) == timeout ]] || fail "expected Result=timeout, got $(prop exo-gait Result)"
log "   without READY=1: activating for 4 s (TimeoutStartSec), then failed with Result=timeout"
rm "$U/exo-gait.service.d/zz-silent.conf"
systemctl --user daemon-reload
systemctl --user reset-failed exo-gait.service

log "   starting hualex-sim.target"
t_start=$SECONDS
systemctl --user start hualex-sim.target || fail "systemctl start hualex-sim.target failed"
for svc in "${SERVICES[@]}"; do
  wait_for 60 "$svc active" 'is_active "$svc"'
done
log "   all seven active after $((SECONDS - t_start)) s"
for svc in "${SERVICES[@]}"; do
  [[ $(prop "$svc" Type) == notify ]] || fail "$svc is not Type=notify"
  exec_us=$(prop "$svc" ExecMainStartTimestampMonotonic)
  active_us=$(prop "$svc" ActiveEnterTimestampMonotonic)
  status=$(prop "$svc" StatusText)
  [[ -n "$status" ]] || fail "$svc: active without a STATUS= from the service (no READY=1 message?)"
  [[ $active_us -gt $exec_us ]] || fail "$svc: active at $active_us us, not after its start at $exec_us us"
  [[ $(prop "$svc" NRestarts) -eq 0 ]] || fail "$svc restarted while starting: $(tail -n 5 "$W/logs/$svc.log")"
  uid=$(stat -c %u "/proc/$(prop "$svc" MainPID)")
  [[ $uid -ne 0 ]] || fail "$svc runs as root, not as the dynamic user"
  printf '   %-15s READY=1 %5d ms after exec, uid %s, status "%s"\n' "$svc" $(((active_us - exec_us) / 1000)) "$uid" "$status"
done
uids=$(for svc in "${SERVICES[@]}"; do stat -c %u "/proc/$(prop "$svc" MainPID)"; done | sort -u | wc -l)
[[ $uids -eq 1 ]] || fail "the services should share one dynamic user (User=hualex), got $uids UIDs"

# --- 2. the cluster runs --------------------------------------------------------------------
log "2. the cluster runs"
wait_for 30 "the controller commands (joint states reach it)" 'test "$(status_number exo-controller commands)" -gt 0'
wait_for 60 "the controller runs a learned policy" 'test "$(status_number exo-controller policy)" -gt 0'
wait_for 30 "the learner updates" 'test "$(status_number exo-learner updates)" -gt 0'
log "   controller: $(prop exo-controller StatusText); learner: $(prop exo-learner StatusText)"
controller_pid=$(prop exo-controller MainPID)
policy=$(chrt -p "$controller_pid" | sed -n 's/.*current scheduling policy: //p')
priority=$(chrt -p "$controller_pid" | sed -n 's/.*current scheduling priority: //p')
# LimitRTPRIO=50 is granted where the manager may raise a hard limit (CAP_SYS_RESOURCE; a real
# PID 1 can); then the loop runs SCHED_FIFO 50 as the unprivileged user. Where the manager cannot
# (this sandbox's root lacks CAP_SYS_RESOURCE), the service must say so and run on (rt auto).
rtprio_limit=$(awk '/^Max realtime priority/ { print $4 }' "/proc/$controller_pid/limits")
if [[ "$rtprio_limit" -ge 50 ]]; then
  [[ "$policy" == SCHED_FIFO && "$priority" == 50 ]] \
    || fail "the controller's loop should run SCHED_FIFO 50 (RLIMIT_RTPRIO $rtprio_limit), got $policy $priority"
  log "   controller loop: $policy $priority as uid $(stat -c %u /proc/$controller_pid) (LimitRTPRIO=$rtprio_limit)"
else
  grep -q 'level=warning.*real-time: not applied' "$W/logs/exo-controller.log" \
    || fail "RLIMIT_RTPRIO is $rtprio_limit, but the controller did not warn that real time was refused"
  [[ "$policy" == SCHED_OTHER ]] || fail "expected SCHED_OTHER without the limit, got $policy"
  log "   LimitRTPRIO=50 not granted here (RLIMIT_RTPRIO $rtprio_limit: the manager cannot raise hard limits,"
  log "   CapBnd $(awk '/^CapBnd/ { print $2 }' /proc/self/status)); the controller warned and runs $policy"
fi

# --- 3. watchdog ---------------------------------------------------------------------------------
log "3. watchdog: SIGSTOP the controller ($controller_pid)"
others_before=$(for svc in "${SERVICES[@]}"; do [[ $svc != exo-controller ]] && echo "$svc=$(prop "$svc" MainPID)"; done)
watchdog=$(prop exo-controller WatchdogUSec)
[[ "$watchdog" == 2s ]] || fail "the controller's WatchdogSec= should be 2 s, is '$watchdog'"
t0=$(date +%s%N)
kill -STOP "$controller_pid"
gone() { ! kill -0 "$1" 2>/dev/null || [[ $(ps -o stat= -p "$1") == Z* ]]; }
# Result=watchdog while the unit waits RestartSec=1 to restart it: systemd's own reason.
wait_for 20 "systemd reports a watchdog timeout of the controller" 'test "$(prop exo-controller Result)" = watchdog'
# Result=watchdog is set when systemd sends SIGABRT; a stopped process only dies of the SIGKILL
# TimeoutAbortSec (2 s) later, so wait for that too (within the same 10 s margin below).
wait_for 12 "the stopped controller is killed after its watchdog fired" 'gone "$controller_pid"'
t_killed=$(date +%s%N)
killed_ms=$(((t_killed - t0) / 1000000))
# The last ping may precede SIGSTOP by up to WatchdogSec/2 (the ping rate) + 100 ms (the helper's
# period): the earliest legitimate kill is ~0.9 s after it.
[[ $killed_ms -ge 800 ]] || fail "the controller was killed ${killed_ms} ms after SIGSTOP: before its 2 s watchdog could fire"
[[ $killed_ms -le 10000 ]] || fail "the controller was killed ${killed_ms} ms after SIGSTOP: later than WatchdogSec 2 s + TimeoutAbortSec 2 s + 6 s margin"
log "   Result=watchdog, the stopped controller killed (signal $(prop exo-controller ExecMainStatus)) ${killed_ms} ms after SIGSTOP"
new_controller() { is_active exo-controller && [[ $(prop exo-controller MainPID) != "$controller_pid" ]]; }
wait_for 20 "a new controller is active" 'new_controller'
t_back=$(date +%s%N)
log "   new controller $(prop exo-controller MainPID) active after $(((t_back - t0) / 1000000)) ms (NRestarts=$(prop exo-controller NRestarts))"
wait_for 30 "the new controller commands" 'test "$(status_number exo-controller commands)" -gt 0'
# The cluster carries on: every service active again. Reported, not asserted, whether a peer
# was restarted too: a process stopped while it holds a Fast DDS 2.9.1 shared-memory port lock can
# make a peer abort on "Interprocess mutex timeout" (as after the kill -9 below); systemd then
# restarts that peer as well (README, "systemd").
for svc in "${SERVICES[@]}"; do
  wait_for 30 "$svc active again after the controller's restart" 'is_active "$svc"'
done
others_after=$(for svc in "${SERVICES[@]}"; do [[ $svc != exo-controller ]] && echo "$svc=$(prop "$svc" MainPID)"; done)
if [[ "$others_before" == "$others_after" ]]; then
  log "   the others kept running; new controller: $(prop exo-controller StatusText)"
else
  log "   NOTE: restarted with the controller: $(comm -13 <(echo "$others_before" | sort) <(echo "$others_after" | sort) | tr '\n' ' ')"
fi

# --- 4. Restart=on-failure -----------------------------------------------------------------------
estimator_pid=$(prop exo-estimator MainPID)
log "4. kill -9 the estimator ($estimator_pid)"
t0=$(date +%s%N)
kill -KILL "$estimator_pid"
new_estimator() { is_active exo-estimator && [[ $(prop exo-estimator MainPID) != "$estimator_pid" ]]; }
wait_for 20 "a new estimator is active" 'new_estimator'
log "   back after $((($(date +%s%N) - t0) / 1000000)) ms (RestartSec=1), NRestarts=$(prop exo-estimator NRestarts)"
# Reported, not asserted (README, "systemd"): a process killed while it holds the lock of a Fast DDS
# 2.9.1 shared-memory port can make a peer throw "Interprocess mutex timeout" and abort; systemd
# then restarts that peer too.
sleep 3
for svc in "${SERVICES[@]}"; do
  [[ $svc == exo-estimator ]] && continue
  before_pid=$(echo "$others_after" | sed -n "s/^$svc=//p")
  [[ $svc == exo-controller ]] && before_pid=$(prop exo-controller MainPID)
  if [[ -n "$before_pid" && $(prop "$svc" MainPID) != "$before_pid" ]]; then
    log "   NOTE: $svc restarted too after the estimator's kill -9: $(grep -m1 -A1 'terminate called' "$W/logs/$svc.log" | tail -n 1)"
  fi
done
commands=$(status_number exo-controller commands)
wait_for 30 "the controller commands again after the estimator's restart" 'test "$(status_number exo-controller commands)" -gt "$commands"'

# --- 5. stop ---------------------------------------------------------------------------------------
wait_for 30 "the learner wrote a checkpoint" 'test -s "$HOME/.config/hualex/learner.ckpt"'
sleep 3  # a few more seconds of recording and learning
log "5. systemctl stop hualex-sim.target"
t0=$(date +%s%N)
systemctl --user stop --no-block hualex-sim.target || fail "systemctl stop hualex-sim.target failed"
# The order: when each service is first seen inactive (one systemctl call per poll, ~0.1 s apart;
# a stopped unit is unloaded at once, so its timestamps cannot be read afterwards).
declare -A stopped_ms=()
units=("${SERVICES[@]/%/.service}")
stop_limit=$(scaled 80)  # TimeoutStopSec=10 each, one after the other
end=$((SECONDS + stop_limit))
while [[ ${#stopped_ms[@]} -lt ${#SERVICES[@]} ]]; do
  [[ $SECONDS -ge $end ]] && fail "not every service stopped within $stop_limit s: ${!stopped_ms[*]}"
  now_ms=$((($(date +%s%N) - t0) / 1000000))
  while IFS=$'\t' read -r id state; do
    id=${id#Id=}
    state=${state#ActiveState=}
    if [[ ( $state == inactive || $state == failed ) && -z "${stopped_ms[${id%.service}]:-}" ]]; then
      stopped_ms[${id%.service}]=$now_ms
    fi
  done < <(systemctl --user show -p Id -p ActiveState "${units[@]}" | paste - - - | cut -f1,2)
  sleep 0.05
done
log "   all seven stopped $((($(date +%s%N) - t0) / 1000000)) ms after systemctl stop"
for svc in "${SERVICES[@]}"; do
  [[ $(prop "$svc" ActiveState) == inactive ]] || fail "$svc is $(prop "$svc" ActiveState) after the stop"
done
# A unit that failed would still be loaded (Result, status); a clean one is gone. Its exit status is
# in its log: each service logs its last line on SIGTERM and exits 0.
for svc in exo-controller exo-estimator exo-monitor exo-learner exo-gait exo-gateway; do
  tail -n 3 "$W/logs/$svc.log" | grep -Eq 'msg="(stopped|summary)' || fail "$svc did not log a clean stop: $(tail -n 2 "$W/logs/$svc.log")"
done
tail -n 1 "$W/logs/exo-sim-nodes.log" | grep -q 'steps, .* commands applied' || fail "exo-sim-nodes did not stop cleanly"
order=$(for svc in "${SERVICES[@]}"; do echo "${stopped_ms[$svc]} $svc"; done | sort -n | awk '{ printf "%s (%s ms) ", $2, $1 }')
log "   stop order: $order"
before() {
  [[ ${stopped_ms[$1]} -le ${stopped_ms[$2]} ]] || fail "$1 stopped after $2 (order: $order)"
}
before exo-sim-nodes exo-gateway
before exo-gateway exo-estimator
before exo-gateway exo-gait
before exo-estimator exo-controller
before exo-gait exo-controller
before exo-controller exo-learner
before exo-learner exo-monitor

monitor_out="$HOME/.config/log/hualex/monitor"
summary="$monitor_out/summary.json"
[[ -s "$summary" ]] || fail "the monitor wrote no $summary"
jq -e '.duration_s > 10 and (.nmse | length) == 4' "$summary" >/dev/null \
  || fail "summary.json is incomplete: $(head -c 300 "$summary")"
for f in tracking.csv status.csv tracking.png; do
  [[ -s "$monitor_out/$f" ]] || fail "the monitor wrote no $f"
done
rows=$(wc -l <"$monitor_out/tracking.csv")
[[ $rows -gt 100 ]] || fail "tracking.csv has only $rows lines"
log "   monitor: summary.json duration $(jq .duration_s "$summary") s, tracking.csv $rows lines"

systemctl --user start exo-learner.service || fail "the learner did not start again"
grep -q 'resumed from checkpoint' <(tail -n 20 "$W/logs/exo-learner.log") \
  || fail "the learner did not resume from its checkpoint: $(tail -n 3 "$W/logs/exo-learner.log")"
log "   learner: $(grep 'resumed from checkpoint' "$W/logs/exo-learner.log" | tail -n 1 | sed 's/.*msg="//; s/"$//')"
systemctl --user stop exo-learner.service

# --- 6. start limit -------------------------------------------------------------------------------
log "6. a gateway that fails at once (CAN interface missing)"
cat >"$W/fail.env" <<EOF
EXO_GATEWAY_ARGS=--can-bus socketcan://exomissing0
EXO_GAIT_ARGS=--log-level nonsense
EOF
for svc in exo-gateway exo-gait; do
  printf '[Service]\nEnvironmentFile=%s\n' "$W/fail.env" >"$U/$svc.service.d/zz-fail.conf"
done
systemctl --user daemon-reload
systemctl --user reset-failed exo-gateway.service exo-gait.service 2>/dev/null
systemctl --user start --no-block exo-gateway.service
# systemd 252 leaves Result=exit-code (not start-limit-hit) when the limit stops an automatic
# restart: what counts is that it stops restarting, after StartLimitBurst=5 starts at most.
settled() { [[ $(prop exo-gateway ActiveState) == failed ]] && sleep 3 && [[ $(prop exo-gateway ActiveState) == failed ]]; }
wait_for 60 "the failing gateway stops being restarted" settled
restarts=$(prop exo-gateway NRestarts)
sleep 3
[[ $(prop exo-gateway ActiveState) == failed && $(prop exo-gateway NRestarts) == "$restarts" ]] \
  || fail "the gateway is restarted beyond its start limit"
[[ $restarts -ge 1 && $restarts -le 5 ]] || fail "expected 1..5 restarts (StartLimitBurst=5), got $restarts"
[[ $(prop exo-gateway ExecMainStatus) == 1 ]] || fail "the gateway should fail with exit 1, got $(prop exo-gateway ExecMainStatus)"
log "   exit 1, restarted $restarts times, then left failed ($(prop exo-gateway Result))"
systemctl --user start --no-block exo-gait.service
wait_for 10 "the misconfigured gait classifier fails" 'test "$(prop exo-gait ActiveState)" = failed'
sleep 2
[[ $(prop exo-gait ExecMainStatus) == 2 && $(prop exo-gait NRestarts) == 0 && $(prop exo-gait ActiveState) == failed ]] \
  || fail "exit 2 (bad option) must not be restarted: status $(prop exo-gait ExecMainStatus), NRestarts $(prop exo-gait NRestarts)"
log "   exit 2 (bad option): not restarted (RestartPreventExitStatus=2)"

# --- 7. the Discovery Server's unit -----------------------------------------------------------
if command -v fast-discovery-server >/dev/null; then
  log "7. exo-discovery.service (fast-discovery-server, the shipped profile: 127.0.0.1:11811)"
  systemctl --user start exo-discovery.service || fail "exo-discovery.service did not start"
  listening() { ss -ulpn 2>/dev/null | grep -q "127.0.0.1:11811 .*pid=$(prop exo-discovery MainPID),"; }
  wait_for 10 "the Discovery Server listens on 127.0.0.1:11811" listening
  uid=$(stat -c %u "/proc/$(prop exo-discovery MainPID)")
  [[ $uid -ne 0 ]] || fail "the Discovery Server runs as root"
  systemctl --user stop exo-discovery.service
  [[ $(prop exo-discovery ActiveState) == inactive ]] || fail "exo-discovery.service did not stop cleanly: $(prop exo-discovery ActiveState)"
  log "   active as uid $uid, listening on 127.0.0.1:11811 only, stopped cleanly"
else
  log "7. skipped: fast-discovery-server not installed (fastdds-tools)"
fi

log "PASSED"
exit 0
