# Sourced by the scripts that run exo-plant and exo-fw as two processes (hil, fault-vcan,
# bench-can), inside whichever runner scripts/vcan-run chose. A slow runner (QEMU's software
# emulation) takes seconds to start a process, so nothing here waits a fixed time: it waits for
# what the next step needs, bounded, and says what it waited for when it gives up. POSIX sh.

# wait_file FILE PID WHAT: until FILE exists (the peer started as PID made it), 120 s at most.
wait_file() {
  _waited=0
  while [ ! -e "$1" ]; do
    if ! kill -0 "$2" 2> /dev/null; then
      echo "peers: $3 exited before it was ready" >&2
      return 1
    fi
    _waited=$((_waited + 1))
    if [ "$_waited" -gt 1200 ]; then
      echo "peers: $3 not ready within 120 s" >&2
      return 1
    fi
    sleep 0.1
  done
}

# wait_rows FILE N PID WHAT: until FILE holds at least N lines (a run that has got going), while
# PID lives, 300 s at most.
wait_rows() {
  _waited=0
  while [ "$(wc -l < "$1" 2> /dev/null || echo 0)" -lt "$2" ]; do
    if ! kill -0 "$3" 2> /dev/null; then
      echo "peers: $4 ended before $1 held $2 lines" >&2
      return 1
    fi
    _waited=$((_waited + 1))
    if [ "$_waited" -gt 3000 ]; then
      echo "peers: $1 did not reach $2 lines within 300 s" >&2
      return 1
    fi
    sleep 0.1
  done
}

# start_plant READY_FILE ARGS...: starts exo-plant in the background (its PID in $plant) and
# returns once it listens on both buses.
start_plant() {
  _ready=$1
  shift
  rm -f "$_ready"
  "$build/sim-host/exo-plant" --ready-file "$_ready" "$@" &
  plant=$!
  wait_file "$_ready" "$plant" exo-plant
}
