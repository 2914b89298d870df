#!/usr/bin/env bash
# The test command (README.md, "Tests"; .ci/run calls exactly this). As root
# on Debian 12 it installs the packages (scripts/install-deps.sh), then runs
# these passes, in this order, each printing its build and test wall time:
#
#   release  `release` preset (build/release): build, then every test but
#            the fuzz label
#   asan     `asan` preset (build/asan): build, then every test but the fuzz
#            and vcan labels under AddressSanitizer + UndefinedBehaviorSanitizer
#   tsan     `tsan` preset (build/tsan): the ipc, loop, dds and e2e tests
#            and what they need, under ThreadSanitizer
#   fuzz     the `fuzz` label of the release tree (libFuzzer harnesses),
#            SOFTGRASP_FUZZ_SECONDS each (default here: 10)
#
# Usage: ./scripts/test.sh [--passes=LIST] [extra ctest arguments]
#   SOFTGRASP_TEST_PASSES=release,asan ./scripts/test.sh   (or --passes=release,asan)
#   SOFTGRASP_TEST_PASSES=release ./scripts/test.sh -L libfem   only the libfem tests
#   ./scripts/test.sh --passes=release -LE slow                 all but the slow ones
# The default (CI's) is every pass. Extra arguments go to each pass's ctest.
# A sanitizer pass fails if any process (a test or a program it spawned)
# left a report in build/<preset>/sanitizer-reports/; they are printed.
# Exit status: 0 if every selected pass passed.
set -uo pipefail
cd "$(dirname "$0")/.."

passes="${SOFTGRASP_TEST_PASSES:-release,asan,tsan,fuzz}"
ctest_args=()
for a in "$@"; do
  case "$a" in
    --passes=*) passes="${a#--passes=}" ;;
    *) ctest_args+=("$a") ;;
  esac
done
IFS=',' read -r -a selected <<<"$passes"
for p in "${selected[@]}"; do
  case "$p" in
    release | asan | tsan | fuzz) ;;
    *)
      echo "test.sh: unknown pass '$p' (passes: release, asan, tsan, fuzz)" >&2
      exit 2
      ;;
  esac
done

bash scripts/install-deps.sh || exit 1

jobs="$(nproc)"
logs="$(mktemp -d)"
trap 'rm -rf "$logs"' EXIT
summary=()
total_passed=0
total_failed=0
status=0
t_start=$SECONDS

# ctest's closing line "N% tests passed, F tests failed out of T" -> counts.
count_tests() {
  local line
  line=$(grep -E '[0-9]+% tests passed, [0-9]+ tests? failed out of [0-9]+' "$1" | tail -n1)
  if [[ $line =~ ([0-9]+)\ tests?\ failed\ out\ of\ ([0-9]+) ]]; then
    echo "$((BASH_REMATCH[2] - BASH_REMATCH[1])) ${BASH_REMATCH[1]}"
  else
    echo "0 0"
  fi
}

# run_pass <name> <preset> [ctest arguments...]: configure, build, test.
run_pass() {
  local name=$1 preset=$2
  shift 2
  local t0=$SECONDS ok=1 build_s test_s
  echo "=== test.sh: pass $name: configure and build (preset $preset)"
  if ! cmake --preset "$preset" >"$logs/$name.configure" 2>&1; then
    cat "$logs/$name.configure"
    ok=0
  elif ! cmake --build --preset "$preset" --parallel "$jobs"; then
    ok=0
  fi
  build_s=$((SECONDS - t0))
  local reports="build/$preset/sanitizer-reports"
  rm -rf "$reports"
  mkdir -p "$reports"
  local t1=$SECONDS passed=0 failed=0
  if [[ $ok -eq 1 ]]; then
    echo "=== test.sh: pass $name: ctest $*"
    # Timing-sensitive tests carry RUN_SERIAL, so -j is safe for the rest.
    if ! ctest --preset "$preset" --parallel "$jobs" "$@" 2>&1 | tee "$logs/$name.ctest"; then
      ok=0
    fi
    read -r passed failed < <(count_tests "$logs/$name.ctest")
    if grep -q 'No tests were found' "$logs/$name.ctest"; then
      # The whole suite of a pass is never empty; a filter given by hand may be.
      if [[ $name == fuzz ]]; then
        echo "=== test.sh: pass fuzz: no test labelled fuzz in this tree"
      elif [[ ${#ctest_args[@]} -eq 0 ]]; then
        ok=0
      fi
    fi
    if compgen -G "$reports/*" >/dev/null; then
      echo "=== test.sh: pass $name: sanitizer reports in $reports:"
      for f in "$reports"/*; do
        echo "--- $f"
        head -n 80 "$f"
      done
      ok=0
    fi
  fi
  test_s=$((SECONDS - t1))
  total_passed=$((total_passed + passed))
  total_failed=$((total_failed + failed))
  local verdict=passed
  if [[ $ok -ne 1 ]]; then
    verdict=FAILED
    status=1
  fi
  summary+=("$(printf '%-8s %-7s build %5ds  test %5ds  total %5ds  (%d passed, %d failed)' \
    "$name" "$verdict" "$build_s" "$test_s" "$((SECONDS - t0))" "$passed" "$failed")")
  echo "=== test.sh: pass $name $verdict: build ${build_s}s, test ${test_s}s, load $(cut -d' ' -f1-3 /proc/loadavg)"
}

for p in "${selected[@]}"; do
  case "$p" in
    release) run_pass release release -LE '^fuzz$' "${ctest_args[@]}" ;;
    # The vcan guest tests run in the release pass only: they test the
    # kernel boundary (a QEMU guest under TCG), which the sanitizers do not
    # see into; their code is sanitized on the host through fakes and the
    # virtual bus (docs/design.md, "CI budget").
    asan) run_pass asan asan -LE '^(fuzz|vcan)$' "${ctest_args[@]}" ;;
    tsan) run_pass tsan tsan "${ctest_args[@]}" ;;
    fuzz)
      # A short pass for CI; docs/design.md ("Fuzzing") says how to run a
      # long one. The release tree is (re)built first, a no-op after the
      # release pass.
      export SOFTGRASP_FUZZ_SECONDS="${SOFTGRASP_FUZZ_SECONDS:-10}"
      run_pass fuzz release -L '^fuzz$' "${ctest_args[@]}"
      ;;
  esac
done

echo "=== test.sh: summary (wall time; load now $(cut -d' ' -f1-3 /proc/loadavg))"
for line in "${summary[@]}"; do echo "  $line"; done
echo "  all      $((SECONDS - t_start))s"
echo "test.sh: $total_passed passed, $total_failed failed"
exit $status
