# Sourced by the cross-build replay tests (compiler_replay_test.sh, aarch64_replay_test.sh):
# two builds of `roost`, each a command line, record a flight with the same seed; each replays
# the other's log; the two simulations' output digest chains must be equal.
#   replay_pair TAG NAME_A "CMD_A" NAME_B "CMD_B" SEED HOURS WORKDIR
# Prints one line per check, prefixed by TAG; returns 1 when any check fails.
replay_pair() {
  local tag="$1" na="$2" ca="$3" nb="$4" cb="$5" seed="$6" hours="$7" work="$8" status=0
  local rec rc repl pc t0
  for side in a b; do
    if [ $side = a ]; then rec=$na rc=$ca repl=$nb pc=$cb; else rec=$nb rc=$cb repl=$na pc=$ca; fi
    t0=$(date +%s)
    $rc sim --hours "$hours" --seed "$seed" --quiet --out "$work/$rec" > "$work/$rec.txt"
    $pc replay "$work/$rec" > "$work/$rec.replay" 2>&1 || true
    if grep -q '^bit-exact' "$work/$rec.replay"; then
      echo "$tag: $rec record -> $repl replay, seed $seed: $(grep '^bit-exact' "$work/$rec.replay") ($(( $(date +%s) - t0 )) s)"
    else
      echo "$tag: FAIL: $rec record -> $repl replay, seed $seed:"
      grep -v '^warning: log made by another build' "$work/$rec.replay" | head -12
      status=1
    fi
  done
  local a b
  a=$(grep 'output digest chain' "$work/$na.txt")
  b=$(grep 'output digest chain' "$work/$nb.txt")
  if [ "$a" = "$b" ]; then
    echo "$tag: the same simulation from both builds ($a)"
  else
    echo "$tag: FAIL: $na '$a', $nb '$b'"
    status=1
  fi
  return $status
}
