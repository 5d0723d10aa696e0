#!/usr/bin/env bash
# Before/after output identity (issue #17): runs every invocation of scripts/compare-outputs.cases
# (the demo, the commands the CLI tests run on their fixtures, every command's --help) with an
# OLD and a NEW imdial binary and diffs what each wrote: exit code, stdout, stderr and every file
# and folder under its output folder, byte for byte.
#
#   scripts/compare-outputs.sh [options] OLD_IMDIAL NEW_IMDIAL
#   scripts/compare-outputs.sh [options] --build-base REV NEW_IMDIAL
#
# The OLD binary is a build of an earlier commit. Make one by hand:
#   git worktree add --detach ../imdial-base REV && (cd ../imdial-base && scripts/build.sh)
#   scripts/compare-outputs.sh ../imdial-base/build/tools/imdial build/tools/imdial
# or let --build-base REV do the same into $TMPDIR/imdial-base-<REV> (outside the checkout; kept,
# so the next run only rebuilds what changed):
#   scripts/compare-outputs.sh --build-base 89db9a9 build/tools/imdial
#
# Both binaries run in turn in the SAME scratch folder (so absolute paths in messages match), with
# the same environment: only LC_ALL=C, TZ=UTC, IMDIAL_DATA_DIR=<this checkout>/data, PATH, and
# TMPDIR/HOME inside the scratch folder. Inputs come from this checkout (its data/ and tests/data/)
# and from scripts/compare-fixtures.py (the inputs the tests build in C++ code), never from the
# old binary's source tree. Output: per invocation that differs, its command and the head of the
# diff; then "N invocations, K differ". Exit 0 when identical, 1 when any differ, 2 on misuse.
# What legitimately differs between two runs of one binary is normalised in normalise() below,
# each rule with its reason (today only wall-clock times: replay's and replay-bench's "time_ms"
# and "table_fit_ms"); nothing else is excluded. What is covered, and what is not and why:
# the comments of scripts/compare-outputs.cases. A run takes a few minutes on 2 idle cores.
#
# Options:
#   --build-base REV  build REV (git worktree + scripts/build.sh) and use it as OLD
#   --only REGEX      run only the cases whose name matches REGEX (grep -E), and the cases they
#                     read outputs of ($CASES/NAME)
#   --lines N         diff lines shown per differing case (default 40)
#   --keep            keep the scratch folder (it is kept anyway when something differs)
#   --timeout S       seconds one invocation may take (default 300)
#   --list            print the cases (name and command; with --only, those it runs) and exit
#   --expect FILE     the cases this change means to alter, one "NAME  reason" per line: shown
#                     with their diff, marked expected, not failing the run; a listed case that is
#                     identical, or that names no case, fails it (scripts/compare-outputs.expected
#                     lists those of issue #17 against 89db9a9)
set -uo pipefail

repo="$(cd "$(dirname "$0")/.." && pwd)"
table="$repo/scripts/compare-outputs.cases"
usage() {
  sed -n '7,8p' "$0" | sed 's/^#   /usage: /' >&2
  echo "(see the header of $0)" >&2
  exit 2
}
die() { echo "compare-outputs: $*" >&2; exit 2; }

base_rev="" only="" lines=40 keep=0 timeout_s=300 list=0 expect=""
positional=()
while (($#)); do
  case "$1" in
    --build-base) (($# >= 2)) || usage; base_rev="$2"; shift 2 ;;
    --only) (($# >= 2)) || usage; only="$2"; shift 2 ;;
    --lines) (($# >= 2)) && [[ "$2" =~ ^[0-9]+$ ]] || usage; lines="$2"; shift 2 ;;
    --timeout) (($# >= 2)) && [[ "$2" =~ ^[0-9]+$ ]] || usage; timeout_s="$2"; shift 2 ;;
    --keep) keep=1; shift ;;
    --expect) (($# >= 2)) && [[ -f "$2" ]] || die "--expect needs an existing file"; expect="$(cd "$(dirname "$2")" && pwd)/$(basename "$2")"; shift 2 ;;
    --list) list=1; shift ;;
    -h|--help) sed -n '2,35p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
    --) shift; positional+=("$@"); break ;;
    -*) echo "compare-outputs: unknown option '$1'" >&2; usage ;;
    *) positional+=("$1"); shift ;;
  esac
done

# ------------------------------------------------------------------ the cases
names=() commands=()
add_case() {
  [[ "$1" =~ ^[A-Za-z0-9._-]+$ ]] || die "bad case name '$1' (letters, digits, '.', '-', '_')"
  local n
  for n in "${names[@]}"; do [[ "$n" != "$1" ]] || die "case '$1' is listed twice"; done
  names+=("$1")
  commands+=("$2")
}
read_table() {
  local line name cmd
  [[ -r "$table" ]] || die "no case table $table"
  while IFS= read -r line || [[ -n "$line" ]]; do
    [[ "$line" =~ ^[[:space:]]*(#|$) ]] && continue
    line="${line#"${line%%[![:space:]]*}"}"
    name="${line%%[[:space:]]*}"
    cmd="${line#"$name"}"
    cmd="${cmd#"${cmd%%[![:space:]]*}"}"
    [[ -n "$cmd" ]] || die "case '$name' has no command"
    add_case "$name" "$cmd"
  done <"$table"
}
# tests/data/bad/: NAME.expected's first line is "# imdial ARGS" with {input} and {out}, run as
# tests/tools/bad_inputs_test.cc runs it (words split on blanks, {out} = a file in the case folder).
add_bad_input_cases() {
  local expected name input first word cmd f
  for expected in "$repo"/tests/data/bad/*.expected; do
    name="$(basename "$expected" .expected)"
    input=""
    for f in "$repo/tests/data/bad/$name".*; do [[ "$f" == "$expected" ]] || input="$(basename "$f")"; done
    [[ -n "$input" ]] || die "tests/data/bad/$name.expected has no input file"
    IFS= read -r first <"$expected"
    [[ "$first" == "# imdial "* ]] || die "$expected: first line is not '# imdial ARGS'"
    cmd="imdial"
    for word in ${first#"# imdial "}; do
      word="${word//\{input\}/@INPUT@}"
      word="${word//\{out\}/@OUT@}"
      [[ "$word" =~ ^[A-Za-z0-9_./,:=@+-]+$ ]] || word="$(printf '%q' "$word")"
      word="${word//@INPUT@/\"\$REPO/tests/data/bad/$input\"}"
      word="${word//@OUT@/\"\$OUT/out\"}"
      cmd+=" $word"
    done
    add_case "bad.$name" "$cmd"
  done
}
read_table
add_bad_input_cases

# A case that reads $CASES/NAME/ needs case NAME to have run before it.
declare -A index_of needs
for i in "${!names[@]}"; do index_of["${names[$i]}"]=$i; done
for i in "${!names[@]}"; do
  rest="${commands[$i]}" deps=""
  while [[ "$rest" =~ \$CASES/([A-Za-z0-9._-]+) ]]; do
    dep="${BASH_REMATCH[1]}"
    rest="${rest#*"\$CASES/$dep"}"
    [[ -n "${index_of[$dep]:-}" ]] || die "case '${names[$i]}' reads \$CASES/$dep, which is no case"
    ((${index_of[$dep]} < i)) || die "case '${names[$i]}' reads \$CASES/$dep, which runs after it"
    deps+=" ${index_of[$dep]}"
  done
  needs[$i]="$deps"
done
declare -A chosen
for i in "${!names[@]}"; do
  [[ -z "$only" ]] || grep -Eq -- "$only" <<<"${names[$i]}" || continue
  chosen[$i]=1
done
((${#chosen[@]})) || die "--only '$only' matches no case"
for ((i = ${#names[@]} - 1; i >= 0; i--)); do  # with --only, add what the chosen cases read
  [[ -n "${chosen[$i]:-}" ]] || continue
  for d in ${needs[$i]}; do chosen[$d]=1; done
done
selected=()
for i in "${!names[@]}"; do [[ -z "${chosen[$i]:-}" ]] || selected+=("$i"); done

if ((list)); then
  for i in "${selected[@]}"; do printf '%-26s %s\n' "${names[$i]}" "${commands[$i]}"; done
  exit 0
fi


# Every command of tools/commands.cc and every subcommand should have its help.* case.
check_help_cases() {
  local cmd sub file have
  have=" ${names[*]} "
  for cmd in $(sed -n 's/^ *{"\([a-z-]*\)", ".*/\1/p' "$repo/tools/commands.cc"); do
    [[ "$have" == *" help.$cmd "* ]] || echo "compare-outputs: warning: no help.$cmd case in $table" >&2
    file="$repo/tools/cmd_${cmd//-/_}.cc"
    [[ -f "$file" ]] || continue
    for sub in $(perl -0ne 'print "$1\n" while /add_subcommand\(\s*"([^"]+)"/g' "$file"); do
      [[ "$have" == *" help.$cmd.$sub "* ]] || echo "compare-outputs: warning: no help.$cmd.$sub case in $table" >&2
    done
  done
}
check_help_cases

# ------------------------------------------------------------------ the binaries
build_base() {
  local rev="$1" sha dir
  sha="$(git -C "$repo" rev-parse --verify --quiet "$rev^{commit}")" || die "--build-base: '$rev' is not a commit"
  dir="${TMPDIR:-/tmp}/imdial-base-${sha:0:12}"
  if [[ ! -e "$dir/.git" ]]; then
    echo "compare-outputs: git worktree add --detach $dir $rev" >&2
    git -C "$repo" worktree add --detach "$dir" "$sha" >&2 || die "cannot add a worktree at $dir"
  fi
  local extra=(-DIMDIAL_BUILD_TESTS=OFF)  # only the binary is needed
  command -v ccache >/dev/null && extra+=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache)
  echo "compare-outputs: building $rev in $dir" >&2
  (cd "$dir" && scripts/build.sh "${extra[@]}") >&2 || die "the build of $rev failed"
  old="$dir/build/tools/imdial"
}

if [[ -n "$base_rev" ]]; then
  ((${#positional[@]} == 1)) || usage
  new="${positional[0]}"
  build_base "$base_rev"
else
  ((${#positional[@]} == 2)) || usage
  old="${positional[0]}" new="${positional[1]}"
fi
for b in "$old" "$new"; do [[ -f "$b" && -x "$b" ]] || die "'$b' is not an executable file"; done
old="$(realpath "$old")" new="$(realpath "$new")"
command -v python3 >/dev/null || die "python3 is needed (scripts/compare-fixtures.py)"


# ------------------------------------------------------------------ running one side
work="$(mktemp -d "${TMPDIR:-/tmp}/imdial-compare.XXXXXX")" || die "cannot make a scratch folder"
scratch="$work/run"  # the one path both sides run in
trap 'rm -rf "$work"; exit 130' INT TERM
mkdir -p "$work/bin"
python3 "$repo/scripts/compare-fixtures.py" "$work/inputs" || { rm -rf "$work"; die "compare-fixtures.py failed"; }

run_side() {  # SIDE BINARY
  local side="$1" bin="$2" i name meta start
  rm -rf "$scratch"
  mkdir -p "$scratch/cases" "$scratch/tmp" "$scratch/home"
  cp -a "$work/inputs" "$scratch/in"
  ln -sfn "$bin" "$work/bin/imdial"  # the same path for both binaries ($IMDIAL, and `imdial` on PATH)
  for i in "${selected[@]}"; do
    name="${names[$i]}"
    meta="$work/$side/meta/$name"
    mkdir -p "$meta" "$scratch/cases/$name"
    start=$EPOCHREALTIME
    (cd "$scratch/cases/$name" &&
      exec env -i PATH="$work/bin:/usr/local/bin:/usr/bin:/bin" HOME="$scratch/home" TMPDIR="$scratch/tmp" \
        LC_ALL=C TZ=UTC IMDIAL_DATA_DIR="$repo/data" IMDIAL="$work/bin/imdial" \
        REPO="$repo" IN="$scratch/in" CASES="$scratch/cases" OUT="$scratch/cases/$name" \
        timeout -k 10 "$timeout_s" bash -c "${commands[$i]}") </dev/null >"$meta/stdout" 2>"$meta/stderr"
    echo "$?" >"$meta/exit"
    echo "$name $start $EPOCHREALTIME" >>"$work/$side/seconds"  # not compared: the side times
  done
  mv "$scratch" "$work/$side/tree"
}

# ------------------------------------------------------------------ normalisation
# What differs between two runs of the same binary, made equal on both sides (found by running
# the script with OLD = NEW). Each rule: the files it touches (a find -path pattern), a fixed
# string that such files contain (a quick filter), a sed -E expression, and one line saying why.
normalise_rule() {  # SIDE_FOLDER PATH_PATTERN KEY SED_EXPRESSION
  find "$1/meta" "$1/tree" -type f -path "$2" -print0 | xargs -0 -r grep -lIZF -- "$3" | xargs -0 -r sed -i -E "$4"
}
normalise() {  # SIDE_FOLDER
  local root="$1"
  # replay and replay-bench report wall-clock times: each episode's, each method's, the table fit's.
  normalise_rule "$root" '*' '_ms":' 's/"(time_ms|table_fit_ms)":[-+.0-9eE]+/"\1":<ms>/g'
}

# The files and folders under each case folder, with type and mode (diff -r compares contents).
write_manifests() {  # SIDE_FOLDER
  local root="$1" i name
  for i in "${selected[@]}"; do
    name="${names[$i]}"
    (cd "$root/tree/cases/$name" && find . -mindepth 1 -printf '%y %m %P\n' | LC_ALL=C sort) >"$root/meta/$name/files"
  done
}

# ------------------------------------------------------------------ compare
side_seconds() { awk '{ t += $3 - $2 } END { printf "%.0f", t }' "$work/$1/seconds"; }
echo "compare-outputs: ${#selected[@]} invocations; old $old, new $new; scratch $work" >&2
run_side old "$old"
run_side new "$new"
for side in old new; do
  normalise "$work/$side"
  write_manifests "$work/$side"
done

for i in "${selected[@]}"; do printf '%s\t%s\n' "${names[$i]}" "${commands[$i]}"; done >"$work/cases.tsv"
report_args=("$work" "$work/cases.tsv" "$lines")
if [[ -n "$expect" ]]; then
  # Every listed name must be a case; only the selected ones go to the report (--only).
  : >"$work/expected"
  while IFS= read -r line || [[ -n "$line" ]]; do
    entry="${line%%#*}"; read -r name _ <<<"$entry" || true
    [[ -n "${name:-}" ]] || continue
    [[ -n "${index_of[$name]+x}" ]] || die "$expect: '$name' names no case"
    [[ -z "${chosen[${index_of[$name]}]:-}" ]] || printf '%s\n' "$entry" >>"$work/expected"
  done <"$expect"
  report_args+=("$work/expected")
fi
python3 "$repo/scripts/compare-report.py" "${report_args[@]}"
rc=$?
((rc == 0 || rc == 1)) || die "compare-report.py failed (exit $rc); the results are in $work"
echo "compare-outputs: old side $(side_seconds old) s, new side $(side_seconds new) s" >&2
if ((rc == 1)); then
  echo "compare-outputs: both sides kept in $work (old/, new/: meta/NAME/{exit,stdout,stderr,files}, tree/cases/NAME/)" >&2
  exit 1
fi
if ((keep)); then
  echo "compare-outputs: kept $work" >&2
else
  rm -rf "$work"
fi
exit 0
