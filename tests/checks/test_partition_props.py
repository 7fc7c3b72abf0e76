"""Property tests of the partition proofs: random partitions against a brute-force oracle.

Three families: intervals of one real receptor with random open and closed ends, bit
patterns of `virtual v = bits(...)` over 2-5 bools, and a bool with a real. Each is
built sometimes as an exact tiling, sometimes perturbed (an end flipped, a subspace
dropped or widened), sometimes at random. The oracle decides overlap, gap and emptiness
on a complete set of test points (for intervals: every endpoint, the midpoints between
sorted endpoints, and one point beyond each end; for bits: every pattern). The checker
must agree, and every witness it prints must really lie in both subspaces / in none.
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from fractions import Fraction
from itertools import combinations

from hypothesis import HealthCheck, event, given, settings
from hypothesis import strategies as st

from reactc.checks import check
from reactc.diagnostics import Diagnostics
from reactc.parser import parse
from reactc.source import Source

# The profile's number of examples: hypothesis's 100, or 1000 under --many (tests/conftest.py).
SETTINGS = settings(deadline=None, suppress_health_check=[HealthCheck.too_slow])

POINTS = [-2.0, -0.5, 0.0, 0.1, 0.3, 0.7, 1.0, 2.5, 10.0]


def run_checker(text: str) -> Diagnostics:
    diags = Diagnostics()
    spec = parse(Source("prop.react", text), diags)
    assert spec is not None, [d.message for d in diags.items]
    check(spec, diags)
    return diags


def spec_text(decls: list[str], preds: list[str]) -> str:
    rules = [f"    S{i}: {p} -> {'continue' if i == 0 else 'fix'}" for i, p in enumerate(preds)]
    return "\n".join(["controller p", "period 10 ms", "effector m", *decls, "task go {",
                      "  partition {", *rules, "  }",
                      "  main reaction r { step { m += 1 } }",
                      *(["  reaction fix { step { m -= 1 } }"] if len(preds) > 1 else []), "}", ""])


# ---- what the checker said ----------------------------------------------------------

@dataclass
class Verdict:
    overlaps: dict[tuple[int, int], str]  # pair of subspace indices -> witness text
    gap: str | None  # witness text
    empty: set[int]
    other: list[str]  # any other diagnostic: must not happen


def verdict(diags: Diagnostics) -> Verdict:
    v = Verdict({}, None, set(), [])
    for d in diags.items:
        if m := re.fullmatch(r"subspaces S(\d+) and S(\d+) overlap", d.message):
            w = re.fullmatch(r"witness: (.*) lies in both", d.notes[0].message)
            assert w, d.notes[0].message
            v.overlaps[(int(m.group(1)), int(m.group(2)))] = w.group(1)
        elif "does not cover every reading" in d.message:
            w = re.fullmatch(r"witness: (.*) lies in no subspace", d.notes[0].message)
            assert w, d.notes[0].message
            v.gap = w.group(1)
        elif m := re.fullmatch(r"subspace S(\d+) can never hold over the declared domains", d.message):
            assert d.severity == "warning"
            v.empty.add(int(m.group(1)))
        else:
            v.other.append(f"{d.severity}: {d.message}")
    return v


_BITS = re.compile(r"(\w+) = 0b([01]+) \(([^)]*)\)")
_NUM = re.compile(r"(\w+) = (-?[0-9.]+(?:e[-+]?[0-9]+)?)(?: \(exactly (-?\d+/\d+)\))?")


def parse_witness(text: str) -> dict[str, object]:
    """'v = 0b101 (G1 = 1, ...)' -> {'v': 5}; 'd = 0.3' -> {'d': Fraction}; bools -> 0/1."""
    out: dict[str, object] = {}
    for m in _BITS.finditer(text):
        name, pattern, inner = m.groups()
        bits = dict(part.split(" = ") for part in inner.split(", "))
        assert "".join(bits.values()) == pattern, f"bits disagree with the pattern: {text}"
        out[name] = int(pattern, 2)
    rest = _BITS.sub("", text)
    for m in _NUM.finditer(rest):
        name, shown, exact = m.groups()
        # a decimal alone is that double exactly (as the spec's literals are); otherwise
        # the exact rational follows, and the decimal is its nearest double
        value = Fraction(exact) if exact else Fraction(float(shown))
        if exact:
            assert float(value) == float(shown), text
        out[name] = value
    return out


# ---- (a) intervals of one real receptor ---------------------------------------------

@dataclass(frozen=True)
class Interval:
    lo: float | None
    lo_closed: bool
    hi: float | None
    hi_closed: bool

    def holds(self, x: Fraction) -> bool:
        if self.lo is not None and not (x >= Fraction(self.lo) if self.lo_closed else x > Fraction(self.lo)):
            return False
        if self.hi is not None and not (x <= Fraction(self.hi) if self.hi_closed else x < Fraction(self.hi)):
            return False
        return True

    def text(self, var: str, style: int) -> str:
        parts = []
        if self.lo is not None:
            op = "<=" if self.lo_closed else "<"
            parts.append(f"{self.lo!r} {op} {var}" if style % 2 == 0 else
                         f"{var} {'>=' if self.lo_closed else '>'} {self.lo!r}")
        if self.hi is not None:
            op = "<=" if self.hi_closed else "<"
            parts.append(f"{var} {op} {self.hi!r}" if style < 2 else
                         f"not ({var} {'>' if self.hi_closed else '>='} {self.hi!r})")
        return " and ".join(parts) or "true"


@st.composite
def tiling(draw, points=POINTS) -> list[Interval]:
    """Cut the line at sorted points; each cut point goes to one side, maybe perturbed."""
    cuts = sorted(draw(st.lists(st.sampled_from(points), min_size=1, max_size=5, unique=True)))
    # per cut: which side holds the cut point: "left", "right", "both" (overlap), "none" (gap)
    sides = [draw(st.sampled_from(["left", "right"] * 4 + ["both", "none"])) for _ in cuts]
    out = []
    for i in range(len(cuts) + 1):
        lo = cuts[i - 1] if i > 0 else None
        hi = cuts[i] if i < len(cuts) else None
        lo_closed = i > 0 and sides[i - 1] in ("right", "both")
        hi_closed = i < len(cuts) and sides[i] in ("left", "both")
        out.append(Interval(lo, lo_closed, hi, hi_closed))
    if len(out) > 1 and draw(st.integers(0, 5)) == 0:
        out.pop(draw(st.integers(0, len(out) - 1)))  # a gap
    if draw(st.integers(0, 5)) == 0:  # widen one: an overlap, unless it is already unbounded
        i = draw(st.integers(0, len(out) - 1))
        iv = out[i]
        out[i] = Interval(None, False, iv.hi, iv.hi_closed) if draw(st.booleans()) else \
            Interval(iv.lo, iv.lo_closed, None, False)
    order = draw(st.permutations(range(len(out))))
    return [out[i] for i in order]


@st.composite
def random_intervals(draw, points=POINTS) -> list[Interval]:
    def one():
        lo = draw(st.one_of(st.none(), st.sampled_from(points)))
        hi = draw(st.sampled_from(points)) if lo is None else draw(st.one_of(st.none(), st.sampled_from(points)))
        return Interval(lo, draw(st.booleans()), hi, draw(st.booleans()))
    return [one() for _ in range(draw(st.integers(1, 4)))]


def interval_test_points(intervals: list[Interval], domain: tuple[float, float] | None) -> list[Fraction]:
    ends = {Fraction(e) for iv in intervals for e in (iv.lo, iv.hi) if e is not None}
    if domain is not None:
        ends |= {Fraction(domain[0]), Fraction(domain[1])}
        ends = {e for e in ends if domain[0] <= e <= domain[1]}
    s = sorted(ends) or [Fraction(0)]
    pts = list(s) + [(a + b) / 2 for a, b in zip(s, s[1:])]
    if domain is None:
        pts += [s[0] - 1, s[-1] + 1]
    return pts


def oracle(preds, points) -> tuple[set[tuple[int, int]], bool, set[int]]:
    """preds: callables point -> bool. Overlapping pairs, whether a gap exists, empty ones."""
    overlaps, gap, hit = set(), False, set()
    for p in points:
        holding = [i for i, f in enumerate(preds) if f(p)]
        hit.update(holding)
        overlaps.update(combinations(holding, 2))
        gap = gap or not holding
    empty = set(range(len(preds))) - hit
    event("sound" if not (overlaps or gap) else "overlap and gap" if overlaps and gap
          else "overlap" if overlaps else "gap")
    if empty:
        event("an empty subspace")
    return overlaps, gap, empty


@SETTINGS
@given(intervals=st.one_of(tiling(), tiling(), random_intervals()),
       style=st.integers(0, 3),
       domain=st.sampled_from([None, None, (0.0, 2.5), (-0.5, 1.0)]))
def test_real_intervals_agree_with_the_oracle(intervals, style, domain) -> None:
    ty = "real" if domain is None else f"real [{domain[0]!r} .. {domain[1]!r}]"
    text = spec_text([f"receptor x : {ty}"], [iv.text("x", style) for iv in intervals])
    v = verdict(run_checker(text))
    assert not v.other, v.other
    pts = interval_test_points(intervals, domain)
    overlaps, gap, empty = oracle([iv.holds for iv in intervals], pts)
    assert bool(v.overlaps) == bool(overlaps), (text, v, overlaps)
    assert (v.gap is not None) == gap, (text, v)
    assert v.empty == empty, (text, v, empty)
    for (i, j), w in v.overlaps.items():
        x = Fraction(parse_witness(w).get("x", 0))  # "(any reading)" when no predicate names x
        assert intervals[i].holds(x) and intervals[j].holds(x), (text, w)
        assert domain is None or domain[0] <= x <= domain[1], (text, w)
    if v.gap is not None:
        x = parse_witness(v.gap)["x"]
        assert not any(iv.holds(x) for iv in intervals), (text, v.gap)
        assert domain is None or domain[0] <= x <= domain[1], (text, v.gap)


def test_the_exact_boundary_is_found() -> None:
    """d < 0.3 and d > 0.3: the only gap is 0.3 itself, and the witness says so."""
    v = verdict(run_checker(spec_text(["receptor d : real"], ["d < 0.3", "d > 0.3"])))
    assert v.gap == "d = 0.3" and not v.overlaps and not v.other


# ---- (b) bit patterns -----------------------------------------------------------------

@dataclass(frozen=True)
class BitsPred:
    patterns: frozenset[int]  # v == p for each
    at_least: int | None  # or v >= k

    def holds(self, v: int) -> bool:
        return v in self.patterns or (self.at_least is not None and v >= self.at_least)

    def text(self, n: int) -> str:
        terms = [f"v == 0b{p:0{n}b}" for p in sorted(self.patterns)]
        if self.at_least is not None:
            terms.append(f"v >= {self.at_least}")
        return " or ".join(terms)


@st.composite
def bit_partitions(draw) -> tuple[int, list[BitsPred]]:
    n = draw(st.integers(2, 5))
    size = 1 << n
    k = draw(st.integers(1, min(6, size)))
    owner = [draw(st.integers(0, k - 1)) for _ in range(size)]  # each pattern to one subspace
    sets = [set(p for p in range(size) if owner[p] == i) for i in range(k)]
    for _ in range(draw(st.integers(0, 2))):  # perturb: drop a pattern, or give it twice
        p, i = draw(st.integers(0, size - 1)), draw(st.integers(0, k - 1))
        if draw(st.booleans()):
            sets[owner[p]].discard(p)
        else:
            sets[i].add(p)
    preds = []
    for s in sets:
        at_least = None
        if s and draw(st.integers(0, 2)) == 0:  # write a top run of patterns as v >= k
            lo = max(s)
            while lo - 1 in s:
                lo -= 1
            if max(s) == size - 1:
                at_least, s = lo, {p for p in s if p < lo}
        if draw(st.integers(0, 9)) == 0:
            at_least = size  # never holds
        if s or at_least is not None:
            preds.append(BitsPred(frozenset(s), at_least))
    if not preds:
        preds = [BitsPred(frozenset({0}), None)]
    return n, preds


@SETTINGS
@given(case=bit_partitions())
def test_bit_patterns_agree_with_the_oracle(case) -> None:
    n, preds = case
    names = [f"G{i + 1}" for i in range(n)]
    decls = [f"receptor {g} : bool" for g in names] + [f"virtual v = bits({', '.join(names)})"]
    text = spec_text(decls, [p.text(n) for p in preds])
    v = verdict(run_checker(text))
    assert not v.other, v.other
    overlaps, gap, empty = oracle([p.holds for p in preds], range(1 << n))
    # finite domains are enumerated: every overlapping pair is reported
    assert set(v.overlaps) == overlaps, (text, v)
    assert (v.gap is not None) == gap, (text, v)
    assert v.empty == empty, (text, v)
    for (i, j), w in v.overlaps.items():
        val = parse_witness(w)["v"]
        assert preds[i].holds(val) and preds[j].holds(val), (text, w)
        assert f"v = 0b{val:0{n}b} (" + ", ".join(
            f"{g} = {b}" for g, b in zip(names, f"{val:0{n}b}")) + ")" == w, w
    if v.gap is not None:
        val = parse_witness(v.gap)["v"]
        assert not any(p.holds(val) for p in preds), (text, v.gap)


# ---- (c) a bool and a real ------------------------------------------------------------

@dataclass(frozen=True)
class Mixed:
    flag: bool | None  # G holds / not G / either
    iv: Interval | None

    def holds(self, g: bool, x: Fraction) -> bool:
        return (self.flag is None or self.flag == g) and (self.iv is None or self.iv.holds(x))

    def text(self, style: int) -> str:
        parts = [] if self.flag is None else ["G" if self.flag else "not G"]
        if self.iv is not None:
            t = self.iv.text("x", style)
            parts.append(f"({t})" if len(parts) else t)
        return " and ".join(parts)


@st.composite
def mixed_partitions(draw) -> list[Mixed]:
    if draw(st.booleans()):  # G splits first, each side tiled on its own
        out = []
        for flag in (False, True):
            if draw(st.integers(0, 3)) == 0:
                out.append(Mixed(flag, None))
            else:
                out += [Mixed(flag, iv) for iv in draw(tiling())]
        return out
    ivs = draw(random_intervals())
    return [Mixed(draw(st.sampled_from([None, False, True])), iv) for iv in ivs] + \
        ([Mixed(draw(st.booleans()), None)] if draw(st.booleans()) else [])


@SETTINGS
@given(parts=mixed_partitions(), style=st.integers(0, 3))
def test_bool_and_real_agree_with_the_oracle(parts, style) -> None:
    text = spec_text(["receptor G : bool", "receptor x : real"], [p.text(style) for p in parts])
    v = verdict(run_checker(text))
    assert not v.other, v.other
    xs = interval_test_points([p.iv for p in parts if p.iv is not None], None) \
        if any(p.iv for p in parts) else [Fraction(0)]
    pts = [(g, x) for g in (False, True) for x in xs]
    overlaps, gap, empty = oracle([lambda pt, p=p: p.holds(*pt) for p in parts], pts)
    assert bool(v.overlaps) == bool(overlaps), (text, v, overlaps)
    assert (v.gap is not None) == gap, (text, v)
    assert v.empty == empty, (text, v)

    def point(w: str) -> tuple[bool, Fraction]:
        vals = parse_witness(w)
        return bool(vals.get("G", 0)), Fraction(vals.get("x", 0))  # an unnamed reading is free

    for (i, j), w in v.overlaps.items():
        g, x = point(w)
        assert parts[i].holds(g, x) and parts[j].holds(g, x), (text, w)
    if v.gap is not None:
        g, x = point(v.gap)
        assert not any(p.holds(g, x) for p in parts), (text, v.gap)
