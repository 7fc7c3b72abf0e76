"""Requirements' monitors: the IR part (ir.py), lowering from the checked formulas
(lower.py) and the reference judgement the interpreter makes (reference.py)."""
