"""How the C finds the subspace that holds, built from what the partition's proof found:
a `switch` on one finite int reading (the proof's value table), a balanced decision tree
over one real reading (the proof's exact interval sets), or else the predicates tested
in order (the chain)."""

from __future__ import annotations

from . import ast as A
from . import ir
from .checks.intervals import Piece
from .checks.model import Model
from .checks.proof import TaskProof
from .checks.walk import names_in
from .cnames import Places
from .expr.literals import c_real, single_cut

SWITCH_LIMIT = 4096  # largest finite domain classified by a switch on its values


def classifier(model: Model, proof: TaskProof, places: Places, real: str = "double") -> ir.Classifier:
    rules = proof.subspaces
    otherwise = next((i for i, r in enumerate(rules) if r.is_otherwise), None)
    reads = any(model.symbols.get(n.name) is not None and model.symbols[n.name].kind != "const"
                for r in rules if r.pred is not None for n in names_in(r.pred) if isinstance(n, A.Name))
    chain = ir.Classifier("chain", reads_state=reads, otherwise=otherwise,
                          chain=tuple(i for i, r in enumerate(rules) if not r.is_otherwise))
    key = proof.reading if proof.classified else None
    if key is None or model.symbols[key].kind == "param":
        return chain
    ty = model.symbols[key].ty
    assert ty is not None
    if proof.table is not None and ty.kind == "int" and len(proof.table) <= SWITCH_LIMIT:
        return _switch(places.place(key).c, proof.table)
    if proof.sets is not None:
        return _tree(places.place(key).c, proof.sets, real) or chain
    return chain


def _switch(value_c: str, table: dict[int, int]) -> ir.Classifier:
    groups: dict[int, list[int]] = {}
    for value in sorted(table):
        groups.setdefault(table[value], []).append(value)
    cases = tuple(ir.SwitchCase(tuple(vs), j) for j, vs in sorted(groups.items(), key=lambda kv: kv[1][0]))
    return ir.Classifier("switch", c_value=value_c, cases=cases)


def _tree(place_c: str, sets: tuple[list[Piece], ...], real: str = "double") -> ir.Classifier | None:
    """The subspaces' interval sets cut at their boundaries and searched by halving.
    Leaves in order; the cut between two neighbours is `x < v` when v belongs to the
    right one, `x <= v` when it belongs to the left. Outside the domain is a fault, never
    classified. A float reading (--real float) is cut at the single that keeps the cut exact."""
    pieces = sorted(((p, j) for j, st in enumerate(sets) for p in st), key=lambda t: (t[0].lo, t[0].lo_open))
    if not pieces:
        return None
    leaves, cuts = [pieces[0][1]], []
    for (p, _), (q, j) in zip(pieces, pieces[1:]):
        if j == leaves[-1]:
            continue
        cuts.append(("<" if p.hi_open else "<=", p.hi))
        leaves.append(j)

    def build(lo: int, hi: int) -> ir.TreeNode:  # leaves[lo..hi]
        if lo == hi:
            return ir.TreeNode(subspace=leaves[lo])
        mid = (lo + hi) // 2
        op, v = cuts[mid]
        cut = c_real(single_cut(op, v), "float") if real == "float" else c_real(v)
        return ir.TreeNode(c_test=f"{place_c} {op} {cut}", low=build(lo, mid), high=build(mid + 1, hi))

    return ir.Classifier("tree", reads_state=len(leaves) > 1, tree=build(0, len(leaves) - 1))
