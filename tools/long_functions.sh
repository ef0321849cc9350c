#!/usr/bin/env bash
# Lists the C++ functions longer than N lines (default 100), longest first:
#
#   tools/long_functions.sh [-n N] [DIR ...]        (DIRs default: core hal io platform sim eval apps)
#
# One line a function: "LINES path:first-last name". A function's length counts
# the lines from the first line of its signature to its closing brace, both
# included; lambdas and local classes count toward the function that holds them.
# Member functions defined inside a class count on their own. Comments, string
# literals (raw strings too) and preprocessor lines are skipped before scanning.
# Left out: tests/, sim/fuzz/corpus and generated data (core/generated/, and
# embeddings_data.cpp, priors_data.cpp wherever they are: tables, not code).
#
# A rough scan (brace matching, no real parser): a function whose body is built
# by macros may be missed. Exit status: 0 when none is over N, 1 when some are,
# 2 on a usage error. Needs bash and python3 only.
set -euo pipefail
N=100
while [ $# -gt 0 ]; do
  case "$1" in
    -n) N=${2:?"-n needs a number"}; shift 2 ;;
    -h|--help) sed -n '2,16p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
    --) shift; break ;;
    -*) echo "long_functions.sh: unknown option $1" >&2; exit 2 ;;
    *) break ;;
  esac
done
case "$N" in ''|*[!0-9]*) echo "long_functions.sh: -n takes a whole number" >&2; exit 2 ;; esac
ROOT=$(cd "$(dirname "$0")/.." && pwd)
cd "$ROOT"
if [ $# -eq 0 ]; then set -- core hal io platform sim eval apps; fi

SCAN=$(cat <<'PY'
import re, signal, sys

signal.signal(signal.SIGPIPE, signal.SIG_DFL)  # quiet under `| head`

LIMIT = int(sys.argv[1])

def strip(text):
    """Blank out comments, string/char literals and preprocessor lines, keeping
    every newline so that line numbers stay."""
    out, i, n = [], 0, len(text)
    at_line_start = True
    while i < n:
        c = text[i]
        if at_line_start and c == '#':
            # Preprocessor line, with its backslash continuations.
            while i < n and text[i] != '\n':
                if text[i] == '\\' and i + 1 < n and text[i + 1] == '\n':
                    out.append('\n'); i += 2; continue
                i += 1
            continue
        if c == '\n':
            out.append('\n'); i += 1; at_line_start = True; continue
        if c in ' \t\r':
            out.append(c); i += 1; continue
        at_line_start = False
        if text.startswith('//', i):
            while i < n and text[i] != '\n':
                i += 1
            continue
        if text.startswith('/*', i):
            j = text.find('*/', i + 2)
            j = n if j < 0 else j + 2
            out.append('\n' * text.count('\n', i, j)); i = j; continue
        m = re.match(r'(?:u8|u|U|L)?R"([^ ()\\\t\n]{0,16})\(', text[i:i + 24])
        if m and not (i > 0 and (text[i - 1].isalnum() or text[i - 1] == '_')):
            end = ')' + m.group(1) + '"'
            j = text.find(end, i + m.end())
            j = n if j < 0 else j + len(end)
            out.append('""' + '\n' * text.count('\n', i, j)); i = j; continue
        if c == '"' or (c == "'" and not (i > 0 and text[i - 1].isalnum())):
            # A ' after an alphanumeric is a digit separator (1'000), not a char literal.
            j = i + 1
            while j < n and text[j] != c and text[j] != '\n':
                j += 2 if text[j] == '\\' else 1
            out.append(c + c); i = j + 1; continue
        out.append(c); i += 1
    return ''.join(out)

TOKEN = re.compile(r'[A-Za-z_]\w*|::|->|\d[\w.\']*|\S')
ACCESS = {'public', 'private', 'protected'}

def header_kind(toks):
    """What a '{' opens, from the tokens since the last ';', '{' or '}' at this scope."""
    words = [t for t, _ in toks]
    # Drop a leading template<...> prefix.
    while words[:1] == ['template'] and len(words) > 1 and words[1] == '<':
        depth, k = 0, 1
        while k < len(words):
            depth += {'<': 1, '>': -1}.get(words[k], 0)
            k += 1
            if depth == 0:
                break
        words = words[k:]
    if not words:
        return 'block', None
    if words[0] in ('namespace', 'extern') or words[:2] == ['inline', 'namespace']:
        return 'scope', None
    if words[0] in ('class', 'struct', 'union') or words[:2] in (['typedef', 'struct'], ['typedef', 'class']):
        # The (possibly qualified) name: "struct A::Impl : Base" -> A::Impl.
        k = 1 if words[0] != 'typedef' else 2
        name = ''
        while k < len(words) and (re.match(r'[A-Za-z_]\w*$', words[k]) or words[k] == '::'):
            if words[k] not in ('final', 'alignas'):
                name += words[k]
            k += 1
        return 'scope', (name or None)
    if words[0] == 'enum' or words[:2] == ['typedef', 'enum']:
        return 'block', None
    if '(' not in words:
        return 'block', None          # brace initialiser, aggregate, enum body
    depth = 0
    for k, w in enumerate(words):
        if w in '([':
            depth += 1
        elif w in ')]':
            depth -= 1
        elif w == '=' and depth == 0 and not (k > 0 and words[k - 1] in ('operator', '=', '!', '<', '>')):
            return 'block', None      # an initialiser (a namespace-scope lambda counts as data)
    k = words.index('(')
    name = words[k - 1] if k > 0 else '?'
    if name == 'operator' and k + 1 < len(words):
        name = 'operator' + words[k] + words[k + 1]
    elif k > 1 and words[k - 2] == 'operator':
        name = 'operator' + name
    # Qualify the name: A::B::name
    j = k - 3 if name.startswith('operator') and words[k - 1] != 'operator' else k - 2
    while j >= 1 and words[j] == '::' and re.match(r'[A-Za-z_~]', words[j - 1]):
        name = words[j - 1] + '::' + name
        j -= 2
    if j >= 0 and words[j] == '~':
        name = '~' + name
    return 'function', name

def scan(path, text):
    found = []
    code = strip(text)
    # stack entries: kind ('scope' | 'block' | 'function'), and for functions (name, first line)
    stack = []
    header = []                 # (token, line) since the last ';' '{' '}' at a non-function scope
    in_function = 0             # depth of braces inside the current function
    func = None
    line = 1
    pos = 0
    for m in TOKEN.finditer(code):
        line += code.count('\n', pos, m.start())
        pos = m.start()
        t = m.group(0)
        if in_function:
            if t == '{':
                in_function += 1
            elif t == '}':
                in_function -= 1
                if in_function == 0:
                    name, first = func
                    found.append((line - first + 1, path, first, line, name))
                    func = None
                    header = []
            continue
        if t == '{':
            # In a constructor's initialiser list, "member{...}" is not the body.
            words = [w for w, _ in header]
            if header and re.match(r'[A-Za-z_]\w*$', words[-1]) and words[-1] not in ('const', 'noexcept', 'override', 'final', 'mutable') \
                    and ':' in words and '(' in words and words.index('(') < len(words) and \
                    any(w == ':' for w in words[words.index('('):]):
                stack.append(('init', None))
                header.append((t, line))
                continue
            kind, name = header_kind(header)
            if kind == 'function':
                classes = [c for k, c in stack if k == 'scope' and c]
                if classes and '::' not in name:
                    name = '::'.join(classes + [name])   # a member defined in its class
                func = (name, header[0][1])
                in_function = 1
            else:
                stack.append((kind, name))
                header = []
            continue
        if t == '}':
            if stack and stack[-1][0] == 'init':
                stack.pop()
                header.append((t, line))
                continue
            if stack:
                stack.pop()
            header = []
            continue
        if stack and stack[-1][0] == 'block':
            continue            # inside an initialiser or enum: nothing to find
        if stack and stack[-1][0] == 'init':
            header.append((t, line))
            continue
        if t == ';':
            header = []
            continue
        if t == ':' and header and header[-1][0] in ACCESS:
            header = []
            continue
        header.append((t, line))
    return found

results = []
for path in sys.stdin.read().split('\n'):
    if not path:
        continue
    with open(path, encoding='utf-8', errors='replace') as f:
        results.extend(scan(path, f.read()))
long_ones = sorted((r for r in results if r[0] > LIMIT), key=lambda r: (-r[0], r[1], r[2]))
for n, path, a, b, name in long_ones:
    print(f'{n:5d} {path}:{a}-{b} {name}')
if not long_ones:
    print(f'no function over {LIMIT} lines')
sys.exit(1 if long_ones else 0)
PY
)

find "$@" -type f \( -name '*.cpp' -o -name '*.cc' -o -name '*.hpp' -o -name '*.h' \) \
     -not -path '*/tests/*' -not -path 'tests/*' -not -path '*/fuzz/corpus/*' -not -path 'core/generated/*' \
     -not -name 'embeddings_data.cpp' -not -name 'priors_data.cpp' | sort |
python3 -c "$SCAN" "$N"
