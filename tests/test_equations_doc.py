"""docs/equations.md: every seed equation is listed, and the page stays true to the code.

The checks (each has a test below that feeds it a deliberately broken input, so none can pass vacuously):

(a) every equation cited anywhere in ``src/nrotor`` (``seed 000 eq. (14)``, ``eqs. (20)-(22)``,
    ``eqs. (11), (16)``, ``(A1)-(A6)``, ``eq. 7``, ``Definition 2``, ``Algorithm 1, steps 4-5``) has a
    row on the page, under the seed it belongs to;
(b) every ``nrotor.…`` name on the page can be imported (module, then ``getattr`` for
    ``Class.method`` and the like);
(c) every test node id ``tests/….py::name`` on the page names a test function that exists (found by
    parsing the file with ``ast``; the tests are not run);
(d) the page lists exactly the equations of the two seeds (1-28 for seed 000; 1-27, A1-A6,
    Definitions 1-2, Proposition 1 and the eight steps of Algorithm 1 for seed 002), every row names an
    implementation and a test or says why not, a "changed" row links to the page that explains the
    change, relative links resolve, and the counts stated on the page match its rows.

Which seed a citation belongs to: the ``seed NNN`` written right before it (``seed 002 eq. (17)``);
otherwise the seed last named in the same paragraph (``seed 002 §V ... eq. (5)``, also ``seed-NNN`` and
``seedNNN``); otherwise the seed the file names most often.  Appendix equations, Definitions,
Proposition 1 and Algorithm 1 exist only in seed 002 and go to it unless explicitly prefixed.
"""

from __future__ import annotations

import ast
import importlib
import re
from dataclasses import dataclass
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
PAGE = ROOT / "docs" / "equations.md"
SRC = ROOT / "src" / "nrotor"

#: every numbered item of the two seeds (read from the seed texts in /work/shared/seeds)
EXPECTED = {
    "000": frozenset(f"({k})" for k in range(1, 29)),
    "002": frozenset({f"({k})" for k in range(1, 28)} | {f"(A{k})" for k in range(1, 7)}
                     | {"Def. 1", "Def. 2", "Prop. 1"} | {f"Alg. 1 step {k}" for k in range(1, 9)}),
}
ONLY_002 = ("(A", "Def.", "Prop.", "Alg.")
STATUSES = ("as printed", "changed", "not implemented")


# ----------------------------------------------------------------------------- citations in the source
@dataclass(frozen=True)
class Citation:
    file: str
    line: int
    seed: str | None      #: None: no seed named anywhere in the file
    label: str            #: "(14)", "(A1)", "Def. 2", "Prop. 1", "Alg. 1 step 4"
    text: str             #: the matched text


_NUM = r"A?\d{1,2}"
_P_REF = re.compile(r"\(\s*(" + _NUM + r")\s*\)")                      # (15), (A1)
_B_REF = re.compile(r"(" + _NUM + r")(?!\w)(?!\.\d)")                   # 15, A1 (only after "eq.")
_SEP = re.compile(r"\s*(,|-|–|—|/|=|\band\b|\bor\b|\bto\b)\s*(?:eqs?\.\s*)?", re.I)
_SEED = re.compile(r"\bseed[ _-]?(00\d)(?!\d)", re.I)
_EQ = re.compile(r"\b(?:eqs?|equations?)\b(\.?)\s*", re.I)
_A_ALONE = re.compile(r"(?<![\w(])(?=\(\s*A\d{1,2}\s*\))")
_DEF = re.compile(r"\bdefinitions?\s+(\d)((?:\s*(?:,|-|–|\band\b)\s*\d)*)", re.I)
_PROP = re.compile(r"\bpropositions?\s+(\d)", re.I)
_ALG = re.compile(r"\balgorithm\s+1\b[\s,;:(]*steps?\s+(\d)((?:\s*(?:,|-|–|\band\b)\s*\d)*)", re.I)
_ANY = re.compile("|".join(f"(?P<{k}>{p.pattern})" for k, p in
                           (("seed", _SEED), ("eq", _EQ), ("alone", _A_ALONE), ("defn", _DEF),
                            ("prop", _PROP), ("alg", _ALG))), re.I)


def _expand(first: str, sep: str, last: str) -> list[str]:
    """``first``-``last`` as a range when the separator is a dash and both ends have the same kind."""
    if sep in "-–—" and first[0].isdigit() == last[0].isdigit():
        a, b = int(first.lstrip("A")), int(last.lstrip("A"))
        if a < b <= a + 30:
            pre = "" if first[0].isdigit() else "A"
            return [f"{pre}{k}" for k in range(a + 1, b + 1)]
    return [last]


def _refs_after(text: str, pos: int, bare_ok: bool) -> tuple[list[str], int]:
    """Equation numbers of the list starting at ``pos`` (``(5), (13)-(15)``); returns (numbers, end)."""
    m = _P_REF.match(text, pos)
    bare = False
    if not m and bare_ok:
        m, bare = _B_REF.match(text, pos), True
    if not m:
        return [], pos
    nums, end = [m.group(1).upper()], m.end()
    while True:
        s = _SEP.match(text, end)
        if not s:
            break
        # a bare list goes on only through a range ("eq. 13-15"); "eq. 10, 2 blades" stops at 10
        n = _P_REF.match(text, s.end()) or (_B_REF.match(text, s.end()) if bare and s.group(1) in "-–—"
                                            else None)
        if not n:
            break
        nums += _expand(nums[-1], s.group(1), n.group(1).upper())
        end = n.end()
    return nums, end


def _digits(first: str, rest: str) -> list[str]:
    out = [first]
    for sep, d in re.findall(r"(,|-|–|\band\b)\s*(\d)", rest, re.I):
        out += _expand(out[-1], sep, d)
    return out


def _default_seed(text: str) -> str | None:
    """The seed a file names most often (the first named on a tie); None if it names none."""
    named = [m.group(1) for m in _SEED.finditer(text)]
    return max(dict.fromkeys(named), key=named.count) if named else None


def find_citations(text: str, file: str = "<text>") -> list[Citation]:
    """Every equation citation in ``text``, attributed to a seed (rules in the module docstring)."""
    default = _default_seed(text)
    ctx, para_end, explicit_for = default, -1, None
    out = []
    pos = 0
    while True:
        m = _ANY.search(text, pos)
        if not m:
            return out
        kind, start = m.lastgroup, m.start()
        if start > para_end:                                  # a new paragraph: back to the file's seed
            brk = re.compile(r"\n[ \t]*\n").search(text, start)
            ctx, para_end = default, (brk.start() if brk else len(text))
        if kind == "seed":
            seed = _SEED.match(text, start).group(1)
            nxt = _ANY.search(text, m.end())
            if nxt and nxt.lastgroup != "seed" and re.fullmatch(r"[\s,:]{0,3}", text[m.end():nxt.start()]):
                explicit_for = (nxt.start(), seed)            # "seed 002 eq. (17)": that citation only
            else:
                ctx = seed                                    # "seed 002 §V ...": the rest of the paragraph
            pos = m.end()
            continue
        explicit = explicit_for[1] if explicit_for and explicit_for[0] == start else None
        if kind == "eq":
            head = _EQ.match(text, start)
            nums, end = _refs_after(text, head.end(), bare_ok=head.group(1) == ".")
            labels = [f"({n})" for n in nums]
        elif kind == "alone":
            nums, end = _refs_after(text, start, bare_ok=False)
            labels = [f"({n})" for n in nums]
        else:
            g = {"defn": _DEF, "prop": _PROP, "alg": _ALG}[kind]
            mm = g.match(text, start)
            end = mm.end()
            if kind == "prop":
                labels = [f"Prop. {mm.group(1)}"]
            else:
                labels = [f"Def. {d}" if kind == "defn" else f"Alg. 1 step {d}"
                          for d in _digits(mm.group(1), mm.group(2))]
        line = text.count("\n", 0, start) + 1
        for lab in labels:
            seed = explicit or ("002" if lab.startswith(ONLY_002) else ctx)
            out.append(Citation(file, line, seed, lab, text[start:end]))
        pos = max(end, m.end(), start + 1)


def source_citations(src: Path = SRC) -> list[Citation]:
    out = []
    for p in sorted(src.rglob("*.py")):
        out += find_citations(p.read_text(encoding="utf-8"), str(p.relative_to(src.parents[1])))
    return out


# ----------------------------------------------------------------------------- the page
@dataclass(frozen=True)
class Row:
    seed: str
    line: int
    labels: tuple
    cells: tuple


_LABEL = re.compile(r"\((A?\d{1,2})\)|Def\.\s*(\d)|Prop\.\s*(\d)|Alg\.\s*1\s+step\s+(\d)")
_NAME = re.compile(r"`(nrotor(?:\.[A-Za-z_]\w*)+)`")
_TEST_ID = re.compile(r"`(tests/[\w/]+\.py)((?:::[\w\[\]\-.]+)+)`")
_LINK = re.compile(r"\]\(([^)#\s]+)(?:#[^)]*)?\)")


def parse_page(text: str) -> list[Row]:
    """Table rows under ``## ... seed NNN ...`` headings (a level-2 heading without a seed ends a section)."""
    rows, seed = [], None
    for ln, line in enumerate(text.splitlines(), 1):
        h = re.match(r"(#+)\s", line)
        if h:
            if len(h.group(1)) <= 2:
                s = re.search(r"\bseed\s+(00\d)\b", line, re.I)
                seed = s.group(1) if s else None
            continue
        if seed is None or not line.lstrip().startswith("|"):
            continue
        cells = tuple(c.strip() for c in re.split(r"(?<!\\)\|", line.strip().strip("|")))
        labels = []
        for m in _LABEL.finditer(cells[0]):
            k, d, p, a = m.groups()
            labels.append(f"({k})" if k else f"Def. {d}" if d else f"Prop. {p}" if p else f"Alg. 1 step {a}")
        rows.append(Row(seed, ln, tuple(labels), cells))
    return rows


def page_labels(rows: list[Row]) -> dict[str, set]:
    out = {s: set() for s in EXPECTED}
    for r in rows:
        out.setdefault(r.seed, set()).update(r.labels)
    return out


def missing_citations(citations: list[Citation], rows: list[Row]) -> list[str]:
    """(a) citations whose equation has no row on the page."""
    have = page_labels(rows)
    bad = []
    for c in citations:
        ok = c.label in have.get(c.seed, set()) if c.seed else any(c.label in v for v in have.values())
        if not ok:
            bad.append(f"{c.file}:{c.line}: seed {c.seed or '?'} {c.label} ({c.text!r}) is not on docs/equations.md")
    return bad


def resolve(name: str):
    """Import the longest module prefix of ``name`` and ``getattr`` the rest."""
    parts = name.split(".")
    for i in range(len(parts), 0, -1):
        mod = ".".join(parts[:i])
        try:
            obj = importlib.import_module(mod)
        except ModuleNotFoundError as e:
            if e.name and (mod == e.name or mod.startswith(e.name + ".")):
                continue
            raise
        for a in parts[i:]:
            obj = getattr(obj, a)
        return obj
    raise ModuleNotFoundError(name)


def missing_names(text: str) -> list[str]:
    """(b) ``nrotor.…`` names on the page that cannot be imported."""
    bad = []
    for name in sorted(set(_NAME.findall(text))):
        try:
            resolve(name)
        except (ImportError, AttributeError) as e:
            bad.append(f"{name}: {type(e).__name__}: {e}")
    return bad


def _defined(tree: ast.Module, path: list[str]) -> bool:
    body = tree.body
    for k, part in enumerate(path):
        want = ast.ClassDef if k < len(path) - 1 else (ast.FunctionDef, ast.AsyncFunctionDef)
        hit = [n for n in body if isinstance(n, want) and n.name == part]
        if not hit:
            return False
        body = hit[0].body
    return True


def missing_tests(text: str, root: Path = ROOT) -> list[str]:
    """(c) test node ids on the page whose file or function does not exist (parsed, not run)."""
    bad, trees = [], {}
    for file, rest in sorted(set(_TEST_ID.findall(text))):
        node = f"{file}{rest}"
        path = [re.sub(r"\[.*\]$", "", p) for p in rest.split("::")[1:]]
        p = root / file
        if not p.is_file():
            bad.append(f"{node}: no file {file}")
            continue
        if file not in trees:
            trees[file] = ast.parse(p.read_text(encoding="utf-8"))
        if not path[-1].startswith("test") or not _defined(trees[file], path):
            bad.append(f"{node}: no test function {'::'.join(path)} in {file}")
    return bad


def page_problems(text: str, page_dir: Path = PAGE.parent) -> list[str]:
    """(d) completeness and consistency of the page itself."""
    rows = parse_page(text)
    have = page_labels(rows)
    bad = []
    for seed, want in EXPECTED.items():
        if have.get(seed, set()) - want:
            bad.append(f"seed {seed}: rows for equations the seed does not have: {sorted(have[seed] - want)}")
        if want - have.get(seed, set()):
            bad.append(f"seed {seed}: equations without a row: {sorted(want - have.get(seed, set()))}")
    counts = {s: dict.fromkeys(STATUSES, 0) for s in EXPECTED}
    seen = {}
    for r in rows:
        if not r.labels:
            continue
        where = f"line {r.line} ({', '.join(r.labels)})"
        for lab in r.labels:
            if (r.seed, lab) in seen:
                bad.append(f"{where}: seed {r.seed} {lab} also on line {seen[r.seed, lab]}")
            seen[r.seed, lab] = r.line
        if len(r.cells) != 5:
            bad.append(f"{where}: expected 5 cells (eq., statement, implementation, tests, status), got "
                       f"{len(r.cells)}")
            continue
        _, what, impl, tests, status = r.cells
        st = next((s for s in STATUSES if status.lower().startswith(s)), None)
        if st is None:
            bad.append(f"{where}: status must start with one of {STATUSES}: {status[:40]!r}")
        else:
            counts[r.seed][st] += 1
        if not what:
            bad.append(f"{where}: no statement")
        if not _NAME.search(impl) and "not implemented" not in (impl + status).lower():
            bad.append(f"{where}: names no implementation and does not say 'not implemented'")
        if not _TEST_ID.search(tests) and "no test" not in tests.lower():
            bad.append(f"{where}: names no test and does not say 'no test'")
        if st == "changed" and not re.search(r"\]\((?:[^)]*\.md|#[^)]+)", status):
            bad.append(f"{where}: a changed row must link to the page (or note) that explains the change")
    for target in sorted(set(_LINK.findall(text))):
        if "://" not in target and not (page_dir / target).exists():
            bad.append(f"link target {target} does not exist")
    for seed in EXPECTED:
        m = re.search(rf"Seed {seed}: (\d+) rows? — (\d+) as printed, (\d+) changed, (\d+) not implemented",
                      text)
        if not m:
            bad.append(f"no counts line 'Seed {seed}: N rows — a as printed, b changed, c not implemented'")
            continue
        c = counts[seed]
        stated = tuple(int(x) for x in m.groups())
        actual = (sum(c.values()), c["as printed"], c["changed"], c["not implemented"])
        if stated != actual:
            bad.append(f"seed {seed}: counts line says {stated}, the rows give {actual}")
    return bad


# ----------------------------------------------------------------------------- the checks on the real page
@pytest.fixture(scope="module")
def page():
    assert PAGE.is_file(), "docs/equations.md is missing"
    return PAGE.read_text(encoding="utf-8")


def test_every_citation_in_src_is_on_the_page(page):
    cites = source_citations()
    assert len(cites) > 200          # the scan finds the docstrings' citations at all
    assert {c.seed for c in cites} >= {"000", "002"}
    assert missing_citations(cites, parse_page(page)) == []


def test_every_name_on_the_page_imports(page):
    assert len(set(_NAME.findall(page))) > 60
    assert missing_names(page) == []


def test_every_test_id_on_the_page_exists(page):
    assert len(set(_TEST_ID.findall(page))) > 60
    assert missing_tests(page) == []


def test_page_lists_every_seed_equation_once_and_is_consistent(page):
    assert page_problems(page) == []


# ----------------------------------------------------------------------------- the checker itself
@pytest.mark.parametrize("text, want", [
    ("seed 000 eq. (14)", [("000", "(14)")]),
    ("Seed 002 eq. (8): c_T", [("002", "(8)")]),
    ("seed 002 eqs. (20)-(22)", [("002", "(20)"), ("002", "(21)"), ("002", "(22)")]),
    ("seed 002 eqs. (5), (13)-(15)", [("002", "(5)"), ("002", "(13)"), ("002", "(14)"), ("002", "(15)")]),
    ("seed 002 eqs. (11), (15), (16)", [("002", "(11)"), ("002", "(15)"), ("002", "(16)")]),
    ("seed 002 eqs. (9), (11) and (A1)-(A6)",
     [("002", "(9)"), ("002", "(11)")] + [("002", f"(A{k})") for k in range(1, 7)]),
    ("(seed 002 eq. 7).", [("002", "(7)")]),
    ("seed 002 eq. 10, 2 blades", [("002", "(10)")]),
    ("seed 002 eqs. 13-15", [("002", "(13)"), ("002", "(14)"), ("002", "(15)")]),
    ("Seed 002 (A1): the model", [("002", "(A1)")]),
    ("seed 002 model, (A2)/(16)", [("002", "(A2)"), ("002", "(16)")]),
    ("seed 002: (eqs. (11), (16) = (A2))", [("002", "(11)"), ("002", "(16)"), ("002", "(A2)")]),
    ("seed 002 Definitions 1-2, eqs. (2)-(3)",
     [("002", "Def. 1"), ("002", "Def. 2"), ("002", "(2)"), ("002", "(3)")]),
    ("(Algorithm 1, steps 4-5 of seed 002)", [("002", "Alg. 1 step 4"), ("002", "Alg. 1 step 5")]),
    ("seed 002: Algorithm 1 step 6", [("002", "Alg. 1 step 6")]),
    ("seed 002 Proposition 1", [("002", "Prop. 1")]),
    ("Equation (3) of seed 000", [("000", "(3)")]),   # before the mention: the file's seed
    ("Eq. (5) as printed", [(None, "(5)")]),             # no seed in the text at all
    # an explicit prefix binds one citation only; appendix numbers always belong to seed 002
    ("seed 000 eq. (15) ... eq. (16) ... seed 002 eq. (17) ... eq. (9) and (A1)",
     [("000", "(15)"), ("000", "(16)"), ("002", "(17)"), ("000", "(9)"), ("002", "(A1)")]),
    # a mention that is not a prefix holds for the rest of its paragraph; then the file's seed again
    ("Seed 000 plant, seed 000 rotor.\n\nThe seed 002 vehicle: eq. (5) and\neq. (6), eq. (7)\n \neq. (14)",
     [("002", "(5)"), ("002", "(6)"), ("002", "(7)"), ("000", "(14)")]),
    ("seed-000 form (eqs. (15)-(22))", [("000", f"({k})") for k in range(15, 23)]),
    ("``seed000_table2``: eq. (26)", [("000", "(26)")]),
    ("seed 000 says (A1)", [("002", "(A1)")]),            # not explicit: attributed to seed 002
    ("seed 000 (A1)", [("000", "(A1)")]),                 # explicit: kept (and then reported missing)
    # not citations
    ("EQ.T @ EQ, model = \"eq8\", eq8_coefficients, Ref. [5], (steps 1-5), Definitions (python-control)", []),
    ("seed 002 eq. (15), 1/s", [("002", "(15)")]),
    ("np.random.default_rng(seed)  # seed 2", []),
])
def test_citation_regex_on_examples(text, want):
    assert [(c.seed, c.label) for c in find_citations(text)] == want


BROKEN_PAGE = """# x
## Seed 000 — test
| Eq. | What | Implemented in | Tested by | Status |
|---|---|---|---|---|
| (1) | thrust | `nrotor.model.rotor.RotorModel.thrust` | `tests/test_rotor.py::test_eq9_literal_formula_inverts_eq1` | as printed |
| (2) | torque | `nrotor.model.rotor.RotorModel.no_such_method` | `tests/test_rotor.py::test_no_such_test` | changed, no link |
| (3) | power | `nrotor.no_such_module.f` | `tests/test_no_such_file.py::test_x` | as printed |
| (29) | not in the seed | `nrotor.model.rotor.RotorModel` | no test | as printed |
| (4) | | no implementation named | nothing | maybe |

Seed 000: 9 rows — 3 as printed, 1 changed, 0 not implemented
[gone](no_such_page.md)
"""


def test_checker_reports_a_broken_page():
    rows = parse_page(BROKEN_PAGE)
    assert [r.labels for r in rows if r.labels] == [("(1)",), ("(2)",), ("(3)",), ("(29)",), ("(4)",)]
    names = missing_names(BROKEN_PAGE)
    assert any("RotorModel.no_such_method" in b for b in names)
    assert any("nrotor.no_such_module.f" in b for b in names)
    assert not any(b.startswith("nrotor.model.rotor.RotorModel.thrust") for b in names)
    tests = missing_tests(BROKEN_PAGE)
    assert any("test_no_such_test" in b for b in tests) and any("test_no_such_file.py" in b for b in tests)
    assert not any("test_eq9_literal_formula_inverts_eq1" in b for b in tests)
    probs = "\n".join(page_problems(BROKEN_PAGE))
    for needle in ("does not have: ['(29)']", "equations without a row", "seed 002: equations without a row",
                   "must link", "status must start", "names no implementation", "names no test",
                   "no_such_page.md does not exist", "counts line says (9, 3, 1, 0)", "no statement"):
        assert needle in probs, needle


def test_checker_reports_a_citation_missing_from_the_page():
    rows = parse_page(BROKEN_PAGE)
    cites = find_citations('"""seed 000 eq. (1) and eqs. (2)-(3); (A1); seed 002 eq. (5)."""', "fake.py")
    bad = missing_citations(cites, rows)
    assert len(bad) == 2
    assert bad[0].startswith("fake.py:1: seed 002 (A1)") and "seed 002 (5)" in bad[1]


def test_checker_reports_a_misattributed_citation_on_the_real_page(page):
    # seed 000 has no eq. (29) and no appendix: both are reported against the real page
    cites = find_citations("seed 000 eq. (29); seed 000 (A1); seed 002 eq. (28)", "fake.py")
    assert len(missing_citations(cites, parse_page(page))) == 3


def test_test_id_checker_handles_classes_and_parameters(tmp_path):
    (tmp_path / "tests").mkdir()
    (tmp_path / "tests" / "test_x.py").write_text(
        "import pytest\n\n@pytest.mark.parametrize('n', [1])\ndef test_a(n):\n    pass\n\n"
        "class TestB:\n    def test_c(self):\n        pass\n\ndef helper():\n    pass\n")
    text = ("`tests/test_x.py::test_a[1]` `tests/test_x.py::TestB::test_c` `tests/test_x.py::helper` "
            "`tests/test_x.py::TestB::test_d` `tests/test_x.py::test_c`")
    bad = missing_tests(text, tmp_path)
    assert sorted(b.split(":")[2] for b in bad) == ["TestB", "helper", "test_c"]
