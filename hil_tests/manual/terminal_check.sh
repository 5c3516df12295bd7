#!/usr/bin/env bash
# A person at a serial terminal, scripted: starts `meeso bench`, opens it in picocom
# (or pyserial's miniterm: TERMINAL=miniterm) inside a detached tmux session, types
# `id`, a line fixed with Backspace, a line abandoned with Ctrl-C, a bad command with
# a control byte in it, and prints the captured screen. A documented manual check
# (docs/protocol.md, "At a serial terminal"); needs tmux and picocom (apt-get install
# tmux picocom). Exits non-zero if an expected reply is missing from the screen.
set -euo pipefail

here=$(cd "$(dirname "$0")/../.." && pwd)
meeso=${MEESO:-$here/.venv/bin/meeso}
python=${PYTHON:-$here/.venv/bin/python}
terminal=${TERMINAL:-picocom}
for tool in tmux "$terminal"; do
  [ "$tool" = miniterm ] && continue
  command -v "$tool" >/dev/null || { echo "terminal_check: $tool not found (apt-get install $tool)" >&2; exit 2; }
done

run_dir=$(mktemp -d)
session="meeso-term-$$"
link="$run_dir/bench"
cleanup() {
  tmux kill-session -t "$session" 2>/dev/null || true
  [ -n "${bench_pid:-}" ] && kill "$bench_pid" 2>/dev/null || true
  rm -rf "$run_dir"
}
trap cleanup EXIT

"$meeso" bench --link "$link" >"$run_dir/bench.out" 2>"$run_dir/bench.err" &
bench_pid=$!
for _ in $(seq 50); do [ -e "$link" ] && break; sleep 0.1; done
[ -e "$link" ] || { echo "terminal_check: the bench did not start" >&2; cat "$run_dir/bench.err" >&2; exit 1; }

case "$terminal" in
  picocom) cmd="picocom -q -b 115200 --imap lfcrlf $link" ;;
  miniterm) cmd="$python -m serial.tools.miniterm --raw --eol CR $link 115200" ;;
  *) echo "TERMINAL=picocom or miniterm" >&2; exit 2 ;;
esac
tmux new-session -d -s "$session" -x 110 -y 24 "$cmd"
sleep 1.5

keys() { tmux send-keys -t "$session" "$@"; sleep 0.6; }
keys "echo on" Enter            # the device echoes what is typed (picocom does not)
keys "id" Enter
keys "pinh" BSpace "g" Enter    # Backspace fixes a typo: ping runs
keys "dc 3" C-c                 # Ctrl-C abandons the line: nothing runs
keys "get mode" Enter           # ... so the mode is still off
keys "frob" Escape "nicate" Enter   # a bad command with a control byte in it
keys "status" C-u "help" Enter  # Ctrl-U discards "status"

screen=$(tmux capture-pane -p -t "$session")
echo "----- captured screen ($terminal) -----"
echo "$screen"
echo "--------------------------------------"
fail=0
for want in "ok id proto=1" "ok ping tick=" "ok get mode=off" 'err 1 E_UNKNOWN frob\x1Bnicate' "ok help"; do
  grep -qF -- "$want" <<<"$screen" || { echo "terminal_check: missing: $want" >&2; fail=1; }
done
if grep -q "ok dc" <<<"$screen"; then echo "terminal_check: Ctrl-C did not discard 'dc 3'" >&2; fail=1; fi
exit $fail
