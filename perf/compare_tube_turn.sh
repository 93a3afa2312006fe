#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# Whole-run timings of the peer tube turn (perf/tube_turn.cpp) for two builds side by side (the
# execution layer's cost, perf/README.md): medians of REPS interleaved repetitions (base, new,
# base, new, ...) of
#   - 1 thread, machine quiet;
#   - 2 threads, machine quiet;
#   - 2 threads while a spinning process of this script's own holds one core (a busy neighbour);
#   - the new build on 1 thread beside that spinner (what the busy machine alone costs).
# The wall time is tube_turn's own (its JSON line), not the process's start-up.
#
#   perf/compare_tube_turn.sh BASE_TUBE_TURN NEW_TUBE_TURN [DEGREES] [REPS]
#
# BASE is a build of the code to compare against, e.g. made by
#   git worktree add /tmp/base <commit> && cmake -S /tmp/base -B /tmp/base/build \
#     -DCTRFE_BUILD_TESTS=OFF && cmake --build /tmp/base/build --target tube_turn
# Run it on a quiet machine (nothing else busy): the spinner is the only load it wants.
set -euo pipefail
base=${1:?base tube_turn}
new=${2:?new tube_turn}
degrees=${3:-20}
reps=${4:-5}

wall() {  # exe threads -> wall seconds of the turn
  "$1" --threads "$2" --degrees "$degrees" 2>/dev/null |
    sed -n 's/.*"wall_s": \([0-9.]*\).*/\1/p'
}
median() { sort -g | awk '{v[NR] = $1} END {print (NR % 2) ? v[(NR + 1) / 2] : (v[NR / 2] + v[NR / 2 + 1]) / 2}'; }

declare -A times
spin_pid=
spinner_on() { bash -c 'while :; do :; done' & spin_pid=$!; }
spinner_off() {
  if [[ -n $spin_pid ]]; then kill "$spin_pid" 2>/dev/null || true; wait "$spin_pid" 2>/dev/null || true; fi
  spin_pid=
}
trap spinner_off EXIT
# All cases rep by rep, so that the machine's drift over minutes (a VM's speed wanders by a few
# per cent) falls on every case alike: the target compares busy2 with quiet1, not only new with
# base. busy1 (the new build on 1 thread beside the spinner) is the floor a busy machine sets.
for ((r = 0; r < reps; ++r)); do
  times[quiet1/base]+="$(wall "$base" 1) "
  times[quiet1/new]+="$(wall "$new" 1) "
  times[quiet2/base]+="$(wall "$base" 2) "
  times[quiet2/new]+="$(wall "$new" 2) "
  spinner_on
  times[busy2/base]+="$(wall "$base" 2) "
  times[busy2/new]+="$(wall "$new" 2) "
  times[busy1/new]+="$(wall "$new" 1) "
  spinner_off
done

printf '%-32s %10s %10s %8s\n' "case ($degrees deg, $reps reps)" "base s" "new s" "new/base"
for c in quiet1 quiet2 busy2; do
  b=$(tr ' ' '\n' <<< "${times[$c/base]}" | grep . | median)
  n=$(tr ' ' '\n' <<< "${times[$c/new]}" | grep . | median)
  printf '%-32s %10.3f %10.3f %8.3f\n' "$c" "$b" "$n" "$(awk -v n="$n" -v b="$b" 'BEGIN {print n / b}')"
done
q1=$(tr ' ' '\n' <<< "${times[quiet1/new]}" | grep . | median)
b1=$(tr ' ' '\n' <<< "${times[busy1/new]}" | grep . | median)
b2=$(tr ' ' '\n' <<< "${times[busy2/new]}" | grep . | median)
printf 'new: 2 threads beside a spinner / 1 thread quiet = %.3f (target <= 1)\n' \
  "$(awk -v a="$b2" -v b="$q1" 'BEGIN {print a / b}')"
printf 'new: 1 thread beside a spinner / 1 thread quiet = %.3f (the busy machine itself)\n' \
  "$(awk -v a="$b1" -v b="$q1" 'BEGIN {print a / b}')"
# The same ratio rep by rep (each pair a minute apart at most), then its median: the drift cancels.
paired() {  # case_a case_b -> median over reps of a / b
  paste <(tr ' ' '\n' <<< "${times[$1]}" | grep .) <(tr ' ' '\n' <<< "${times[$2]}" | grep .) |
    awk '{print $1 / $2}' | median
}
printf 'new, paired by rep: busy2 / quiet1 = %.3f, busy1 / quiet1 = %.3f\n' \
  "$(paired busy2/new quiet1/new)" "$(paired busy1/new quiet1/new)"
for c in "${!times[@]}"; do printf '  %-12s %s\n' "$c" "${times[$c]}"; done | sort >&2
