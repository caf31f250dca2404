#!/usr/bin/env bash
# Runs every measurement BENCHMARKS.md quotes, one after another, each command's output in
# OUT/<name>.log and a line per run (start, end, load average) in OUT/index.log.
#
#   benches/reference.sh [OUT] [PYTHON]
#
# OUT defaults to out/benchmarks. PYTHON is an interpreter with pysoftvision built in release
# (`maturin build --release -m crates/pysoftvision/Cargo.toml`, then pip install the wheel) and
# opencv-contrib-python-headless, scikit-image, pyfuzzylite, scikit-fuzzy, dask[distributed],
# pytest and Pillow; without it the Python comparisons are skipped. Run it on a machine with
# nothing else at normal priority: the figures are medians, but a busy core still shows.
set -uo pipefail
cd "$(dirname "$0")/.."
out=${1:-out/benchmarks}
py=${2:-}
mkdir -p "$out"
run() {
  local name=$1; shift
  echo "== $name: $* (start $(date -u +%H:%M:%S), load $(cut -d' ' -f1-3 /proc/loadavg))" | tee -a "$out/index.log"
  ( time "$@" ) > "$out/$name.log" 2>&1
  echo "   rc=$? end $(date -u +%H:%M:%S), load $(cut -d' ' -f1-3 /proc/loadavg)" | tee -a "$out/index.log"
}
c=(--warm-up-time 1 --measurement-time 3 --noplot)
cargo build --release --locked --bins --examples --benches -q
run lab_bench cargo bench --locked --bench lab -- "${c[@]}"
run tracking_bench cargo bench --locked -p fuzzy-color --bench tracking -- "${c[@]}" "alpha_cut|track_cycle"
run tracking_workload cargo run --locked --release -p fuzzy-color --example workload -- 2000 20
run fuzzy_bench cargo bench --locked -p softvision-fuzzy --bench inference -- "${c[@]}"
for r in 1 2 3; do run "fuzzy_throughput_$r" cargo run --locked --release -p softvision-fuzzy --example throughput 3; done
run servo_bench cargo bench --locked -p geno-fuzzy --bench servo -- "${c[@]}"
run hausdorff_bench cargo bench --locked -p xidoobot --bench hausdorff -- "${c[@]}"
run circles_bench cargo bench --locked -p ga-circle --bench detect -- "${c[@]}"
run circles_subsets cargo run --locked --release -p ga-circle --example benchmark -- 200
for g in integers3 bits3x16 roulette rulebase49x7; do
  run "genetic_overhead_$g" cargo run --locked --release -p softvision-genetic --example overhead -- "$g" 1000
done
for d in color hausdorff; do
  for m in step ramp sine random; do
    run "xidoobot_${d}_$m" ./target/release/softvision xidoobot --seconds 60 --detector "$d" --motion "$m" --no-gif --out "$out/xidoobot_${d}_$m"
  done
done
run xidoobot_gif ./target/release/softvision xidoobot --seconds 60 --out "$out/xidoobot"
run reproduce_quick ./target/release/softvision reproduce --quick --out "$out/reproduce_quick"
run reproduce_full ./target/release/softvision reproduce --out "$out/reproduce"
if [ -n "$py" ]; then
  run py_lab "$py" benches/compare_lab.py
  run py_tracking "$py" benches/compare_tracking.py
  run py_fuzzy "$py" benches/compare_fuzzy.py
  run py_hausdorff "$py" benches/compare_hausdorff.py --n 50
  run py_circles "$py" benches/compare_circles.py --n 30 --out "$out/compare_circles"
  run py_dask env RAYON_NUM_THREADS=1 "$py" benches/dask_sweep.py
fi
echo "== done $(date -u +%H:%M:%S)" | tee -a "$out/index.log"
