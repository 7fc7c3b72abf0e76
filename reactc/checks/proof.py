"""What the partition proofs found, as a public result: the checker hands it to lowering
(which builds each classifier from it), the pictures, refinement and the language server.

Per task: the subspaces, the arithmetic, which method decided, the readings, the virtuals
seen through, the witnesses (each a reading of machine numbers, checked with the
interpreter's arithmetic before it was printed), the subspaces that can never hold, and,
where the method gives them, each subspace's exact set of one real reading (`sets`) or the
subspace of each value of one finite int reading (`table`)."""

from __future__ import annotations

from dataclasses import dataclass, field

from .. import ast as A
from ..expr.arith import Value
from .evaluate import Evaluator
from .intervals import Set
from .model import Model
from .readings import Reading


@dataclass(frozen=True)
class Witness:
    """A reading that lies in two subspaces (`inside`: their indices) or in none."""

    values: dict[str, Value]  # by reading key ("G1", "prev G1"): machine numbers
    text: str  # as the diagnostic prints it
    inside: tuple[int, ...] = ()


@dataclass
class TaskProof:
    """One partition's proof. Indices are into `subspaces` (source order, an otherwise
    included)."""

    task: str
    subspaces: tuple[A.Subspace, ...]
    real: str
    method: str = "none"  # intervals, enumeration or solver; none when it was refused
    readings: dict[str, Reading] = field(default_factory=dict)
    unfolded: tuple[str, ...] = ()  # virtuals proven through their definitions
    overlaps: dict[tuple[int, int], Witness] = field(default_factory=dict)
    gap: Witness | None = None  # a reading in no subspace (an otherwise takes it)
    empty: frozenset[int] = frozenset()
    reading: str | None = None  # the one reading every predicate reads, if one
    sets: tuple[Set, ...] | None = None  # swept: each subspace's exact set of `reading`
    uncovered: Set | None = None  # swept: the pieces in no subspace that hold a machine number
    table: dict[int, int] | None = None  # enumerated: the subspace of each value of `reading`
    classified: bool = True  # sets and table may classify (False when seen through virtuals)
    refusal: str | None = None  # why there is no proof (the diagnostic says where)
    evaluator: Evaluator | None = field(default=None, repr=False)

    @property
    def holds(self) -> bool:
        """Disjoint and complete (a gap an otherwise takes is no fault of the partition)."""
        otherwise = any(s.is_otherwise for s in self.subspaces)
        return self.refusal is None and not self.overlaps and (self.gap is None or otherwise)

    @property
    def predicates(self) -> list[int]:
        """The indices of the subspaces that have a predicate (not the otherwise)."""
        return [i for i, s in enumerate(self.subspaces) if not s.is_otherwise]

    def holding(self, values: dict[str, Value]) -> list[int] | None:
        """The subspaces whose predicates hold at a reading (by key), in the interpreter's
        arithmetic; an otherwise when none does; None for a fault reading."""
        assert self.evaluator is not None, "a refused proof classifies nothing"
        held = self.evaluator.holding(values)
        if held is None:
            return None
        preds = self.predicates
        out = [preds[i] for i in held]
        if not out:
            out = [i for i, s in enumerate(self.subspaces) if s.is_otherwise]
        return out


@dataclass
class Proof:
    """Every task's partition proof, in one arithmetic."""

    real: str
    tasks: dict[str, TaskProof] = field(default_factory=dict)

    @property
    def holds(self) -> bool:
        return all(t.holds for t in self.tasks.values())


def proof_of(model: Model) -> Proof:
    """The proof the checker left in the model."""
    proof = model.proof
    assert isinstance(proof, Proof), "the partitions were not proven (an earlier phase had errors)"
    return proof
