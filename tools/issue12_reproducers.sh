#!/usr/bin/env bash
# Replays the reproducers of issue 12 (robustness at the edges) against target/release/hubsim
# and prints, for each, the exit code and the first line on stderr (or stdout's first line).
# Usage: cargo build --release -p hubsim && tools/issue12_reproducers.sh
set -u
cd "$(dirname "$0")/.."
B=${HUBSIM:-target/release/hubsim}
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
tip=examples/scenarios/tip-in-road.toml
tir=data/tir/hubsim_example_mf61_205_60R15.tir
show() { # label, command…
  local label=$1; shift
  local err rc
  "$@" >"$T/out" 2>"$T/err"; rc=$?
  err=$(grep -v '^$' "$T/err" | head -1)
  printf '%-44s exit %3s  %s\n' "$label" "$rc" "${err:-$(head -1 "$T/out")}"
}
tirset() { sed -E "s/^($1 *=).*/\1 $2/" "$tir" > "$T/$1.tir"; echo "$T/$1.tir"; }
printf 'time_s,speed_kmh\n0,0\n1e9,0\n' > "$T/c.csv"
show "cycle lasting 1e9 s" $B run --set cycle="$T/c.csv" --out "$T/o"
show "tip-in, duration_s = 100000" $B run $tip --set duration_s=100000 --out "$T/o"
show "cycle list | head -1 (status of hubsim)" bash -c "$B cycle list | head -1 >/dev/null; exit \${PIPESTATUS[0]}"
show "coastdown fit | head -c 10" bash -c "$B coastdown fit examples/coastdown-intervals.csv --test-mass-kg 1450 | head -c 10 >/dev/null; exit \${PIPESTATUS[0]}"
show "cycle list > /dev/full" bash -c "$B cycle list > /dev/full"
for v in -100 1e6 nan; do show "initial_speed_kmh = $v" $B run $tip --set initial_speed_kmh=$v --out "$T/o"; done
for v in 5 -3 inf -inf; do show "initial_clutch = $v" $B run $tip --set initial_clutch=$v --out "$T/o"; done
for v in 7 255; do show "initial_gear = $v" $B run $tip --set initial_gear=$v --out "$T/o"; done
printf 'time_s,speed_kmh,gear\n0,0,1\n2,10,9\n4,0,1\n' > "$T/g9.csv"
show "trace gear 9 on a 6-speed box" $B run --set cycle="$T/g9.csv" --out "$T/o"
cat "$tip" > "$T/lo.toml"; printf '\n[[load_offset]]\nt_s = 0.5\noffsets_n = [nan, 0, 0, 0]\n' >> "$T/lo.toml"
show "load_offset offsets_n = [nan, 0, 0, 0]" $B run "$T/lo.toml" --out "$T/o"
show "roller.set_f2_n_per_kmh2 = -1" $B run examples/scenarios/wltc-roller.toml --set roller.set_f2_n_per_kmh2=-1 --out "$T/o"
show "roller.set_f0_n = nan" $B run examples/scenarios/wltc-roller.toml --set roller.set_f0_n=nan --out "$T/o"
show "engine inertia 1e308" $B run $tip --set powertrain.engine.inertia_kgm2=1e308 --out "$T/o"
cat "$tip" > "$T/sc.toml"; printf '\n[[surface_change]]\nt_s = nan\nwheels = ["FL"]\nsurface = "ice"\n' >> "$T/sc.toml"
show "surface_change t_s = nan" $B run "$T/sc.toml" --out "$T/o"
cat "$tip" > "$T/sw.toml"; printf '\n[[surface_change]]\nt_s = 0.5\nwheels = []\nsurface = "ice"\n' >> "$T/sw.toml"
show "surface_change wheels = []" $B run "$T/sw.toml" --out "$T/o"
for kv in "FNOMIN 1e-320" "PDX1 1e308" "PVX1 1e308" "PVX1 -1e308" "LMUX 1e308" "LMUX -1e308" "LFZO 1e-320" "CAMMIN 1e308" "PKX1 -20" "LKX -1"; do
  set -- $kv; show ".tir $1 = $2" $B tire eval "$(tirset $1 $2)" --fz 4000 --slip 0.05 --json
done
sed -E "s/^(LENGTH *=).*/\1 'mm'/" "$tir" > "$T/mm.tir"; show ".tir [UNITS] LENGTH = 'mm'" $B tire eval "$T/mm.tir" --fz 4000 --slip 0.05
sed -E 's/^(Sv *=).*/\1 1e308/' examples/tires/magic-custom.toml > "$T/sv.toml"; grep -q '^Sv' "$T/sv.toml" || printf 'Sv = 1e308\n' >> "$T/sv.toml"
show "TOML magic Sv = 1e308" $B tire eval "$T/sv.toml" --fz 4000 --slip 0.05
sed -E 's/^(b2 *=).*/\1 1e308/' examples/tires/pacejka89-mxv8.toml > "$T/b2.toml"
show "TOML Pacejka '89 b2 = 1e308" $B tire eval "$T/b2.toml" --fz 4000 --slip 0.05
awk -F, 'NR<=2 || /^#/ {print; next} {print $1","$2",1e-300"}' examples/coastdown-intervals.csv > "$T/dt.csv"
show "interval table dt = 1e-300 s" $B coastdown fit "$T/dt.csv" --test-mass-kg 1450
awk -F, '/^#/ || /^reference/ {print; next} {print "1300,"$2","$3}' examples/coastdown-intervals.csv > "$T/fast.csv"
show "interval table at 1300 km/h" $B coastdown fit "$T/fast.csv" --test-mass-kg 1450
printf 't;v;w\n0,0;10,0;33,3\n0,1;10,1;33,6\n' > "$T/eu.csv"; for k in $(seq 2 60); do printf '%s;%s;%s\n' "$(echo "scale=2; $k/10" | bc | sed 's/^\./0./; s/\./,/')" "10,0" "33,33" >> "$T/eu.csv"; done
show "semicolon + decimal comma log" $B identify radius "$T/eu.csv" --time t --speed v:m/s --wheel-speed w:rad/s --plots "$T/p"
printf '\xef\xbb\xbftime_s,speed_kmh\n0,0\n10,36\n20,0\n' > "$T/bom.csv"
show "BOM before a cycle header" $B cycle info "$T/bom.csv"
show "--speed v_kmh:rpm" $B identify radius "$T/eu.csv" --time t --speed v:rpm --wheel-speed w:rad/s --plots "$T/p"
printf 't,a,b\n' > "$T/flat.csv"; for k in $(seq 0 2000); do printf '%s,1,1\n' "$(echo "scale=3; $k/1000" | bc)" >> "$T/flat.csv"; done
show "align on constant signals" $B align "$T/flat.csv" --time t --reference a --delayed b
show "unknown cycle x.csv" $B run --set cycle=x.csv --out "$T/o"
show "a directory as a tire" $B tire eval /tmp --fz 4000 --slip 0.05
show "a device as a tire" $B tire eval /dev/null --fz 4000 --slip 0.05
show "--slip -0.2,0.1" $B tire eval examples/tires/linear-compact-car.toml --fz 4000 --slip -0.2,0.1
show "--fz 2e7 (above 1e7 N)" $B tire eval examples/tires/linear-compact-car.toml --fz 2e7 --slip 0.1
show "vehicle.road_load = \"x\" (not a number)" $B run --set vehicle.road_load=x --out "$T/o"
show "stand = \"rocket\"" $B run --set stand=rocket --out "$T/o"
show "vehicle.test_mass_kg = 1e308" $B run --set vehicle.test_mass_kg=1e308 --out "$T/o"
