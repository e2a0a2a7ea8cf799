# Sourced by the scripts: each stage prints one line as it starts, sends its
# output to one log, and on failure prints the stage's name and the log's
# tail. Builds show a moving percentage. Every finished stage is appended to
# $CONFGATE_STAGE_TIMES (name<TAB>seconds<TAB>status), when that is set, so
# .ci/run can end with a table of them.
#
#   stage_log FILE                  where the stages' output goes (default /tmp/confgate-build.log)
#   stage NAME -- CMD ARGS...       run CMD as the stage NAME
#   stage_build NAME DIR [ARGS...]  cmake --build DIR ARGS as the stage NAME, percentage shown
#   stage_shown NAME -- CMD ARGS... run CMD as the stage NAME, its output on the terminal and in the log

CONFGATE_LOG=${CONFGATE_LOG:-/tmp/confgate-build.log}

stage_log() {
  CONFGATE_LOG=$1
  mkdir -p "$(dirname "$CONFGATE_LOG")"
  : > "$CONFGATE_LOG"
  echo "confgate: full log in $CONFGATE_LOG"
}

_stage_record() {  # name seconds status
  [ -n "${CONFGATE_STAGE_TIMES:-}" ] && printf '%s\t%s\t%s\n' "$1" "$2" "$3" >> "$CONFGATE_STAGE_TIMES"
  return 0
}

# _stage MODE NAME CMD...: MODE log (output to the log only), shown (to the
# terminal and the log) or build (to the log, a percentage on the terminal).
_stage() {
  local mode=$1 name=$2
  shift 2
  local start=$SECONDS status=0
  echo "==> $name"
  printf '\n==> %s: %s\n' "$name" "$*" >> "$CONFGATE_LOG"
  case $mode in
    log) "$@" >> "$CONFGATE_LOG" 2>&1 || status=$? ;;
    shown) "$@" 2>&1 | tee -a "$CONFGATE_LOG" || status=$? ;;
    build) "$@" 2>&1 | _build_progress || status=$? ;;
  esac
  local took=$((SECONDS - start))
  if [ "$status" -eq 0 ]; then
    _stage_record "$name" "$took" ok
    echo "    done in $took s"
    return 0
  fi
  _stage_record "$name" "$took" failed
  if [ "$mode" != shown ]; then
    echo "confgate: stage '$name' FAILED after $took s; the last lines of $CONFGATE_LOG:" >&2
    tail -n 60 "$CONFGATE_LOG" >&2
  fi
  echo "confgate: stage '$name' FAILED after $took s (full log: $CONFGATE_LOG)" >&2
  return 1
}

# Make's "[ 42%]" lines become a percentage that moves (every 5 points, and at
# 100), and the build's long custom steps are named as they start.
_build_progress() {
  awk -v logfile="$CONFGATE_LOG" '
    { print >> logfile; fflush(logfile) }
    match($0, /^\[ *[0-9]+%\]/) {
      p = substr($0, RSTART + 1, RLENGTH - 3) + 0
      if (p + 20 < shown) shown = -5  # the count restarted (make runs several goals one after another)
      if (p >= shown + 5 || (p == 100 && shown < 100)) { printf "    building: %d%%\n", p; fflush(); shown = p }
    }
    /Generating the embedded default dataset/ {
      print "==> simulating and training the default dataset (about 1-3 min; progress in the log)"; fflush()
    }
  '
}

stage() {
  local name=$1
  shift
  [ "${1:-}" = "--" ] && shift
  _stage log "$name" "$@"
}

stage_shown() {
  local name=$1
  shift
  [ "${1:-}" = "--" ] && shift
  _stage shown "$name" "$@"
}

stage_build() {
  local name=$1 dir=$2
  shift 2
  _stage build "$name ($dir)" cmake --build "$dir" "$@"
}
