# Sourced by the scripts that run exo-plant and exo-fw as two processes (hil, fault-vcan,
# bench-can, tests/vcan), inside whichever runner scripts/vcan-run chose. A slow runner (QEMU's
# software emulation) takes seconds to start a process, so nothing here waits a fixed time: it
# waits for what the next step needs, bounded, and says what it waited for when it gives up.
# POSIX sh.

# wait_for LIMIT_S PID WHAT CMD...: until CMD succeeds, while the process PID (WHAT) lives.
wait_for() {
  _ticks=$(($1 * 10))
  _pid=$2
  _what=$3
  shift 3
  while ! "$@"; do
    if ! kill -0 "$_pid" 2> /dev/null; then
      echo "peers: $_what ended before this held: $*" >&2
      return 1
    fi
    _ticks=$((_ticks - 1))
    if [ "$_ticks" -le 0 ]; then
      echo "peers: $_what: this did not hold within the time allowed: $*" >&2
      return 1
    fi
    sleep 0.1
  done
}

# has_rows FILE N: FILE holds at least N lines.
has_rows() {
  [ "$(wc -l < "$1" 2> /dev/null || echo 0)" -ge "$2" ]
}

# wait_rows FILE N PID WHAT: until FILE holds N lines (a run that has got going), 300 s at most.
wait_rows() {
  wait_for 300 "$3" "$4" has_rows "$1" "$2"
}

# start_plant READY_FILE ARGS...: starts exo-plant in the background (its PID in $plant) and
# returns once it listens on both buses (it creates READY_FILE then), 120 s at most.
start_plant() {
  _ready=$1
  shift
  rm -f "$_ready"
  "$build/sim-host/exo-plant" --ready-file "$_ready" "$@" &
  plant=$!
  wait_for 120 "$plant" exo-plant test -e "$_ready"
}
