#!/usr/bin/env bash
# The flapfsi command: exit code 2 and one clear message for each bad input,
# no output folder left behind; a good run writes every documented file.
set -u
FLAPFSI=$1
SRC=$2
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
export OMP_PROC_BIND=false
pass=0
fail=0
ok() { pass=$((pass + 1)); }
bad() { echo "FAIL: $*"; fail=$((fail + 1)); }

expect_bad_input() {  # name, case text, expected message fragment
  local name=$1 text=$2 fragment=$3
  printf '%s\n' "$text" > "$work/$name.toml"
  local err rc
  err=$("$FLAPFSI" run "$work/$name.toml" --output "$work/out_$name" 2>&1 >/dev/null)
  rc=$?
  [ "$rc" -eq 2 ] || bad "$name: exit code $rc, expected 2 ($err)"
  [ "$(printf '%s\n' "$err" | wc -l)" -eq 1 ] || bad "$name: expected one message line, got: $err"
  printf '%s' "$err" | grep -qF -- "$fragment" || bad "$name: message '$err' lacks '$fragment'"
  [ ! -e "$work/out_$name" ] && [ ! -e "$work/out_$name.partial" ] || bad "$name: left an output folder"
  ok
}

expect_bad_input misspelled $'[flyer]\nwing_mas_ratio = 0.1' "key 'flyer.wing_mas_ratio': unknown key"
expect_bad_input negative_mass $'[flyer]\ntotal_mass_kg = -0.0002' "key 'flyer.total_mass_kg': must be > 0 kg, got -0.0002"
expect_bad_input string_number $'[dynamics]\nduration_beats = "ten"' "key 'dynamics.duration_beats': expected a number, got a string"

err=$("$FLAPFSI" run "$work/missing.toml" --output "$work/out_missing" 2>&1 >/dev/null); rc=$?
[ "$rc" -eq 2 ] && printf '%s' "$err" | grep -q "cannot open the case file" && [ ! -e "$work/out_missing" ] && ok || bad "missing file: rc $rc, '$err'"

"$FLAPFSI" check "$SRC/examples/cases/hawkmoth_forward.toml" > /dev/null && ok || bad "check of the main case failed"
"$FLAPFSI" --help | grep -q "run" && ok || bad "--help does not document run"
"$FLAPFSI" run "$SRC/examples/cases/hawkmoth_forward.toml" --output "$work/short" \
  --set dynamics.duration_beats=2 --set flyer.wing_mass_ratio=0 > "$work/run.log" 2>&1 && ok || bad "short run failed: $(tail -3 "$work/run.log")"
for f in history.csv wingtips.csv summary.json case.toml; do
  [ -s "$work/short/$f" ] && ok || bad "short run did not write $f"
done
head -1 "$work/short/history.csv" | grep -q "^t_beats,t_s,x_m,z_m,pitch_deg,u_mps,w_mps,pitch_rate_degps,Fx_N,Fz_N,My_Nm,theta_a_deg" && ok || bad "history.csv header"
grep -q '"wing_mass_ratio": 0' "$work/short/summary.json" && ok || bad "--set not reflected in summary.json"
grep -q '"status": "completed"' "$work/short/summary.json" && ok || bad "summary status"
"$FLAPFSI" check "$work/short/case.toml" > /dev/null && ok || bad "the resolved case.toml does not load"
echo "$pass passed, $fail failed"
[ "$fail" -eq 0 ]
