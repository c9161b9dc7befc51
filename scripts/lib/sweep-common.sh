# shellcheck shell=bash
# What scripts/sweep-local and scripts/sweep-slurm share: their options, the exo-study they run,
# and which shards are still to run (a shard is complete once its shard-K-of-N.jsonl exists:
# exo-study writes it through a .partial file and renames it at the end).

sweep_usage() {
  cat >&2 <<USAGE
usage: $1 --sweep FILE --out DIR [--shards N] [--exo-study PATH] [--no-plots]
       [--inertia-factor K] [--force-cutoff-hz F] [--no-passivity-layer]
       [--no-oscillation-monitor] $2
USAGE
  exit 2
}

# Parses the shared options into sweep_file, out_dir, shards, exo_study, merge_flags and
# law_flags (passed on to every `exo-study sweep`: the law its cases run); the engine's own
# options go to the callback engine_option NAME VALUE (returns 1 if unknown).
sweep_parse() {
  local name=$1 extra=$2
  shift 2
  sweep_file="" out_dir="" shards=4 exo_study="" merge_flags=() law_flags=()
  while [ $# -gt 0 ]; do
    case "$1" in
      --sweep) sweep_file=${2:-}; shift 2 ;;
      --out) out_dir=${2:-}; shift 2 ;;
      --shards) shards=${2:-}; shift 2 ;;
      --exo-study) exo_study=${2:-}; shift 2 ;;
      --no-plots) merge_flags+=(--no-plots); shift ;;
      --inertia-factor)
        [[ "${2:-}" =~ ^[0-9]+([.][0-9]+)?$ ]] && awk -v k="$2" 'BEGIN { exit !(k <= 10) }' ||
          { echo "$name: --inertia-factor needs a number within [0, 10]" >&2; exit 2; }
        law_flags+=(--inertia-factor "$2"); shift 2 ;;
      --force-cutoff-hz)
        [[ "${2:-}" =~ ^[0-9]+([.][0-9]+)?$ ]] && awk -v f="$2" 'BEGIN { exit !(f <= 400) }' ||
          { echo "$name: --force-cutoff-hz needs a number within [0, 400]" >&2; exit 2; }
        law_flags+=(--force-cutoff-hz "$2"); shift 2 ;;
      --no-passivity-layer) law_flags+=(--no-passivity-layer); shift ;;
      --no-oscillation-monitor) law_flags+=(--no-oscillation-monitor); shift ;;
      *)
        if [ $# -ge 2 ] && engine_option "$1" "$2"; then shift 2; else
          echo "$name: unknown option '$1'" >&2; sweep_usage "$name" "$extra"; fi ;;
    esac
  done
  [ -n "$sweep_file" ] && [ -n "$out_dir" ] || sweep_usage "$name" "$extra"
  [ -f "$sweep_file" ] || { echo "$name: $sweep_file: no such sweep file" >&2; exit 2; }
  [[ "$shards" =~ ^[1-9][0-9]*$ ]] || { echo "$name: --shards must be a positive integer" >&2; exit 2; }
  if [ -z "$exo_study" ]; then
    local root
    root=$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)
    for candidate in "$root/build/host-release/sim-host/exo-study" "$root/build/host-debug/sim-host/exo-study"; do
      if [ -x "$candidate" ]; then exo_study=$candidate; break; fi
    done
    [ -n "$exo_study" ] || { echo "$name: no exo-study built (cmake --build --preset host-release), or give --exo-study" >&2; exit 2; }
  fi
  sweep_file=$(realpath "$sweep_file")
  exo_study=$(realpath "$exo_study")
  mkdir -p "$out_dir"
  out_dir=$(realpath "$out_dir")
}

# The law a shard file's header names, as law_flags would: inertia factor, force cutoff [Hz],
# passivity layer and oscillation monitor ("-" for the parameters' own number).
shard_law() {
  local header factor cutoff layer=on monitor=on
  header=$(head -n 1 "$1")
  factor=$(sed -n 's/.*"inertia_factor": \([0-9.eE+-]*\).*/\1/p' <<< "$header")
  cutoff=$(sed -n 's/.*"force_cutoff_hz": \([0-9.eE+-]*\).*/\1/p' <<< "$header")
  [[ "$header" == *'"passivity_layer": false'* ]] && layer=off
  [[ "$header" == *'"oscillation_monitor": false'* ]] && monitor=off
  echo "${factor:--} ${cutoff:--} $layer $monitor"
}

# Whether two of shard_law's numbers are the same option: both "-", or equal as numbers.
same_law_number() {
  if [ "$1" = - ] || [ "$2" = - ]; then
    [ "$1" = "$2" ]
  else
    awk -v a="$1" -v b="$2" 'BEGIN { exit !(a + 0 == b + 0) }'
  fi
}

# Sets todo=(shard numbers whose file is missing) and prints how many are complete. A shard
# already there of another law (law_flags) is refused: a resume must not merge it unseen.
sweep_todo() {
  local name=$1 k file wanted_factor=- wanted_cutoff=- wanted_layer=on wanted_monitor=on have
  for ((k = 0; k < ${#law_flags[@]}; k++)); do
    case "${law_flags[k]}" in
      --inertia-factor) wanted_factor=${law_flags[k + 1]} ;;
      --force-cutoff-hz) wanted_cutoff=${law_flags[k + 1]} ;;
      --no-passivity-layer) wanted_layer=off ;;
      --no-oscillation-monitor) wanted_monitor=off ;;
    esac
  done
  todo=()
  for ((k = 0; k < shards; k++)); do
    file="$out_dir/shard-$k-of-$shards.jsonl"
    if [ -f "$file" ]; then
      read -r -a have <<< "$(shard_law "$file")"
      if [ "${have[2]}" != "$wanted_layer" ] || [ "${have[3]}" != "$wanted_monitor" ] ||
        ! same_law_number "${have[0]}" "$wanted_factor" ||
        ! same_law_number "${have[1]}" "$wanted_cutoff"; then
        echo "$name: $file is of another law (inertia_factor ${have[0]}, force_cutoff_hz ${have[1]}, passivity layer ${have[2]}, oscillation monitor ${have[3]}; asked: $wanted_factor, $wanted_cutoff, $wanted_layer, $wanted_monitor): remove it or give its options" >&2
        exit 2
      fi
    else
      todo+=("$k")
    fi
  done
  echo "$name: $shards shards: $((shards - ${#todo[@]})) complete, ${#todo[@]} to run"
}

sweep_shard_files() {
  local k
  for ((k = 0; k < shards; k++)); do echo "$out_dir/shard-$k-of-$shards.jsonl"; done
}
