#!/usr/bin/env bash
# deploy/exo-security check (CTest label `unit`, no DDS):
#
#   security_check_test.sh SOURCE_DIR
#
# Credentials made from a roles table pass `check`; after the table grants a role more (here: the
# gait classifier's gait_status taken away from the table the credentials were made with, then
# given back), `check` names that role's permissions as not the grant the table gives and exits
# 2, so an installation that kept older credentials learns why a service is refused. Runs a copy
# of the script in the installed layout (<dir>/exo-security beside <dir>/security/roles).
set -uo pipefail

SRC=$(cd "${1:?usage: security_check_test.sh SOURCE_DIR}" && pwd)
WORK=$(mktemp -d /tmp/exo-security-check-test.XXXXXX)
trap 'rm -rf "$WORK"' EXIT
failures=0
fail() {
  echo "FAILED: $*" >&2
  failures=$((failures + 1))
}

command -v openssl >/dev/null || { echo "SKIPPED: openssl is missing (deploy/exo setup installs it)" >&2; exit 77; }
cp "$SRC/deploy/exo-security" "$WORK/"
cp -r "$SRC/deploy/security" "$WORK/security"
grep -q '^gait  *gait_phase,gait_status ' "$WORK/security/roles" \
  || fail "deploy/security/roles: the gait role does not publish gait_status"
sed -i 's/^\(gait  *gait_phase\),gait_status /\1 /' "$WORK/security/roles"
"$WORK/exo-security" init --dir "$WORK/creds" 2>"$WORK/init.log" || fail "init: $(cat "$WORK/init.log")"

"$WORK/exo-security" check --dir "$WORK/creds" 2>"$WORK/check1.log"
[[ $? -eq 0 ]] || fail "check of fresh credentials: $(cat "$WORK/check1.log")"

cp "$SRC/deploy/security/roles" "$WORK/security/roles"  # the table grants gait_status again
"$WORK/exo-security" check --dir "$WORK/creds" 2>"$WORK/check2.log"
code=$?
[[ $code -eq 2 ]] || fail "check after the roles changed: exit $code, expected 2"
grep -q '^gait/permissions.p7s: not the grant' "$WORK/check2.log" \
  || fail "check did not name the gait role: $(cat "$WORK/check2.log")"
if grep -v '^gait/' "$WORK/check2.log" | grep -q 'permissions.p7s'; then
  fail "check named roles whose grant did not change: $(cat "$WORK/check2.log")"
fi

[[ $failures -eq 0 ]] || exit 1
echo "exo-security check: fresh credentials valid; a role granted more since is named (exit 2)"
