"""reactc.fmt.format_source on small inputs: the spacing, which of the author's line breaks
are kept, where comments go, what is aligned, and the diagnostic of a syntax error."""

from __future__ import annotations

import re
import textwrap
from pathlib import Path

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from reactc.diagnostics import DiagnosticError
from reactc.fmt import format_source
from reactc.grammar import STATEMENT_ENDS, lark_parser

HEAD = "controller t\nperiod 2 ms\n"


def fmt(text: str) -> str:
    out = format_source(textwrap.dedent(text))
    assert format_source(out) == out, "formatting the output again changes it"
    return out


def same(text: str) -> None:
    """text is in the canonical layout already."""
    text = textwrap.dedent(text)
    assert format_source(text) == text


# ---- spacing and line breaks ---------------------------------------------------------------

def test_spacing_is_normalised_and_spellings_kept() -> None:
    assert fmt("""\
        controller   t
        period 2 ms;const a=0b01+0x1F ;const b = -(a+2)*3%2
        param s : real [ 0..1 ] = 1e-6
        effector e {x,y}
        virtual n = not(s>1) and - s<= 2 or e . x>=1
        virtual i = if s>0 then (s) else clamp( s ,0 , 1.50 )
        """) == HEAD + """\
const a = 0b01 + 0x1F
const b = -(a + 2) * 3 % 2
param s : real [0 .. 1] = 1e-6
effector e { x, y }
virtual n = not (s > 1) and -s <= 2 or e.x >= 1
virtual i = if s > 0 then (s) else clamp(s, 0, 1.50)
"""


def test_one_line_blocks_stay_on_one_line_and_broken_ones_get_one_statement_a_line() -> None:
    assert fmt("""\
        controller t
        period 2 ms
        effector e
        memory m : real = 0
        on m > 1 {m = 0;e = 1;}
        on m > 2 { m = 1; e = 2
        }
        task go {
          main reaction M { step {e = 1} ; step { } }
          reaction R {
            step
            {
              e = 1; m = 2
            }
          }
          then halt ok
        }
        """) == HEAD + """\
effector e
memory m : real = 0
on m > 1 { m = 0; e = 1 }
on m > 2 {
  m = 1
  e = 2
}
task go {
  main reaction M { step { e = 1 }; step {} }
  reaction R {
    step {
      e = 1
      m = 2
    }
  } then halt ok
}
"""


def test_a_broken_expression_keeps_its_breaks_aligned_under_its_start() -> None:
    assert fmt("""\
        controller t
        period 2 ms
        effector e
        receptor r : real
        task approach until abs(e - r) < 1 and abs(e + r) < 2
          and r > 0 {
          main reaction M {
            repeat {
              e += clamp(r,
                -1, 1) + 2 *
                  r
            }
          }
        }
        """) == HEAD + """\
effector e
receptor r : real
task approach until abs(e - r) < 1 and abs(e + r) < 2
                    and r > 0 {
  main reaction M {
    repeat {
      e += clamp(r,
                 -1, 1) + 2 *
           r
    }
  }
}
"""


def test_blank_lines_collapse_to_one_and_go_at_the_edges_of_blocks() -> None:
    assert fmt("""\


        controller t


        period 2 ms
        effector e
        task go {

          main reaction M {

            step { e = 1 }


            step { e = 2 }

          }

        }


        """) == """\
controller t

period 2 ms
effector e
task go {
  main reaction M {
    step { e = 1 }

    step { e = 2 }
  }
}
"""


def test_crlf_becomes_lf() -> None:
    assert format_source("controller t\r\nperiod 2 ms\r\n// c\r\neffector e\r\n") == \
        "controller t\nperiod 2 ms\n// c\neffector e\n"


# ---- comments ------------------------------------------------------------------------------

def test_leading_and_trailing_comments_stay_with_their_items() -> None:
    assert fmt("""\
        // the file's comment

        controller t  // the name
        period 2 ms
          // before e, indented wrongly
        effector e   /* after e */
        task go {
            // before M
          main reaction M {
            step { e = 1 }  // after the step
              // the block's last words
          } then halt ok  // after the then
          // the task's last words
        }
        // the end
        """) == """\
// the file's comment

controller t  // the name
period 2 ms
// before e, indented wrongly
effector e  /* after e */
task go {
  // before M
  main reaction M {
    step { e = 1 }  // after the step
    // the block's last words
  } then halt ok  // after the then
  // the task's last words
}
// the end
"""


def test_comments_inside_partitions_and_expressions() -> None:
    assert fmt("""\
        controller t
        period 2 ms
        effector e
        receptor r : real
        virtual v = r /* inline */ + 1 +
          // own line, inside the expression
          2
        task go {
          partition {
            // the neutral one first
            A: r < 1 -> continue  // a
            BB: r >= 1 -> R  /* b */

            // after a blank line
            fault -> halt error "f"
          }
          main reaction M { step { e = 1 } }
          reaction R { step { e = 2; /* after the ; */ e = 3 } }
        }
        """) == HEAD + """\
effector e
receptor r : real
virtual v = r /* inline */ + 1 +
            // own line, inside the expression
            2
task go {
  partition {
    // the neutral one first
    A:  r < 1  -> continue  // a
    BB: r >= 1 -> R         /* b */

    // after a blank line
    fault -> halt error "f"
  }
  main reaction M { step { e = 1 } }
  reaction R { step { e = 2; /* after the ; */ e = 3 } }
}
"""


def test_block_comments_of_several_lines_are_kept_as_written() -> None:
    same("""\
        /* a block comment
             whose lines keep
           their own indentation */
        controller t
        period 2 ms
        effector e  /* trailing,
                       on two lines */
        effector f
        """)


def test_two_block_comments_on_one_line_when_one_spans_lines() -> None:
    """The second comment starts on the line where the first one ends: no blank line
    appears between them when the output is formatted again (it did, once)."""
    out = fmt("controller c\nperiod 1 ms\n/*\n*//*\n*/effector e\n")
    assert out == "controller c\nperiod 1 ms\n/*\n*/\n/*\n*/ effector e\n"


def test_strings_with_comment_marks_are_strings() -> None:
    assert fmt("""\
        controller t
        period 2 ms
        receptor r : bool from "a // b /* c */"
        task go {
          partition {
            A: r -> halt error "x // y"
            B: not r -> continue
          }
          main reaction M { step {} }
        }
        """) == HEAD + """\
receptor r : bool from "a // b /* c */"
task go {
  partition {
    A: r     -> halt error "x // y"
    B: not r -> continue
  }
  main reaction M { step {} }
}
"""


def test_empty_blocks() -> None:
    assert fmt("""\
        controller t
        period 2 ms
        effector e {}
        effector f {
        }
        effector g { /* none yet */ }
        effector h {
          // none yet
        }
        """) == HEAD + """\
effector e {}
effector f {}
effector g { /* none yet */ }
effector h {
  // none yet
}
"""


def test_a_comment_at_the_end_of_the_file_without_a_newline() -> None:
    assert format_source(HEAD + "effector e\n// last") == HEAD + "effector e\n// last\n"
    assert format_source(HEAD + "effector e // last") == HEAD + "effector e  // last\n"
    assert format_source(HEAD + "effector e /* last */") == HEAD + "effector e  /* last */\n"


# ---- alignment ---------------------------------------------------------------------------

def test_trailing_comments_of_a_run_are_aligned() -> None:
    assert fmt("""\
        controller t
        period 2 ms
        param a = 1 // a
        param long_name = 2 // b
        // a comment line does not end the run
        param c = 3
        param d = 4    // d

        param e = 5 // a blank line ends it
        const f = 6 // and so does another kind of declaration
        const gg = 7 // g
        """) == HEAD + """\
param a = 1          // a
param long_name = 2  // b
// a comment line does not end the run
param c = 3
param d = 4          // d

param e = 5  // a blank line ends it
const f = 6   // and so does another kind of declaration
const gg = 7  // g
"""


def test_nested_lines_end_a_run() -> None:
    assert fmt("""\
        controller t
        period 2 ms
        effector e
        task go {
          main reaction M {
            step { e = 1 } // short
            atomic step { // opens
              e = 2 // inner
              e = 3      // inner too
            } // closes
            step { e = 100000 } // after
          }
        }
        """) == HEAD + """\
effector e
task go {
  main reaction M {
    step { e = 1 }  // short
    atomic step {   // opens
      e = 2  // inner
      e = 3  // inner too
    }                    // closes
    step { e = 100000 }  // after
  }
}
"""


def test_partition_rules_align_predicates_and_arrows() -> None:
    assert fmt("""\
        controller t
        period 2 ms
        receptor r : real
        task go {
          partition {
            in_band: r >= 1 and r <= 2 -> continue
            low: r < 1 -> R
            high: otherwise -> halt error "too high"
            fault -> halt error "sensor"
          }
          main reaction M { step {} }
          reaction R { step {} }
        }
        """) == HEAD + """\
receptor r : real
task go {
  partition {
    in_band: r >= 1 and r <= 2 -> continue
    low:     r < 1             -> R
    high:    otherwise         -> halt error "too high"
    fault -> halt error "sensor"
  }
  main reaction M { step {} }
  reaction R { step {} }
}
"""


def test_a_one_line_partition_is_not_aligned() -> None:
    same(HEAD + textwrap.dedent("""\
        receptor r : bool
        task go {
          partition { a: r -> R; bbb: not r -> continue }
          main reaction M { step {} }
          reaction R { step {} }
        }
        """))


def test_a_rule_broken_over_lines_keeps_its_arrow_after_its_last_line() -> None:
    assert fmt("""\
        controller t
        period 2 ms
        receptor r : real
        task go {
          partition {
            a: r < 1 -> continue
            bbbb: r >= 1 and
              r < 2 -> R
            c: r >= 2 -> R
          }
          main reaction M { step {} }
          reaction R { step {} }
        }
        """) == HEAD + """\
receptor r : real
task go {
  partition {
    a:    r < 1  -> continue
    bbbb: r >= 1 and
          r < 2 -> R
    c:    r >= 2 -> R
  }
  main reaction M { step {} }
  reaction R { step {} }
}
"""


def test_parentheses_nested_deeper_than_pythons_recursion_limit() -> None:
    text = HEAD + "const a = " + "(" * 1500 + "1" + ")" * 1500 + "\n"
    assert format_source(text) == text


# ---- the API -------------------------------------------------------------------------------

def test_a_syntax_error_raises_the_parsers_diagnostic() -> None:
    with pytest.raises(DiagnosticError) as e:
        format_source(HEAD + "effector e\nparam x = (1 +\n")
    assert str(e.value).startswith("<stdin>:4:15: error: unexpected end of file")
    assert [d.severity for d in e.value.diags.items] == ["error"]
    with pytest.raises(DiagnosticError) as e:
        format_source("controller t\nconst x += 1\n", "spec.react")
    assert str(e.value).startswith("spec.react:2:9: error: expected '=' here, not '+='")


# ---- idempotence, whatever the input's spacing and comments --------------------------------

ROOT = Path(__file__).resolve().parent.parent.parent
SEEDS = [ROOT / "examples" / "distance" / "distance.react"] + \
    [ROOT / "tests" / "golden" / case / "spec.react" for case in ("halts", "steps_param", "mixed_chain")]
INLINE = [" ", "\t", " /* c */ ", "/*x*/", "/* two\n   lines */", "/* a\n*//* b\n*/"]
AT_LINE_END = ["  // added", "\n// own line\n", "\n\n\n", " /* c */"]
OPEN_END = ["\n", "\n/* c */ ", "\n// own line\n", "  // added\n"]  # where a line end goes on


@settings(max_examples=40, deadline=None)
@given(st.sampled_from(SEEDS), st.lists(st.tuples(st.integers(0, 10**6), st.integers(0, 2), st.integers(0, 4)),
                                        min_size=1, max_size=10))
def test_formatting_is_idempotent_whatever_the_spacing_and_comments(seed: Path, edits: list) -> None:
    """Blanks and comments put between any two tokens (line comments and line ends where a
    line ends, or where it goes on: after an operator, a '{' or a ',') change neither the
    comments nor that a second format is a no-op."""
    text = seed.read_text()
    tokens = [t for t in lark_parser().lex(text) if t.type != "_SEP"]
    spots = [[t.end_pos for t in tokens],
             [t.end_pos for t in tokens if text[t.end_pos:].lstrip(" \t").startswith("\n")],
             [t.end_pos for t in tokens if t.type not in STATEMENT_ENDS]]
    inserts = []
    for where, kind, which in edits:
        texts = (INLINE, AT_LINE_END, OPEN_END)[kind]
        inserts.append((spots[kind][where % len(spots[kind])], texts[which % len(texts)]))
    for pos, insert in sorted(inserts, key=lambda e: -e[0]):  # from the end: the positions stay right
        text = text[:pos] + insert + text[pos:]
    out = format_source(text)
    assert format_source(out) == out
    assert [c for c in re.findall(r"//[^\n]*|/\*.*?\*/", out, re.S)] == \
        [c.rstrip() for c in re.findall(r"//[^\n]*|/\*.*?\*/", text, re.S)]


# ---- long lines ---------------------------------------------------------------------------

def test_a_long_line_of_statements_stays_one_line() -> None:
    """A one-line block of many statements comes out as one line, normalised (the time this
    takes is bench/fmt_scale.py's to measure: linear in the line's length)."""
    n = 2000
    messy = HEAD + "effector e\ntask t { main reaction m { step {" + ";".join(f"e+={i}" for i in range(n)) + "} } }\n"
    out = fmt(messy)
    assert out == HEAD + "effector e\ntask t { main reaction m { step { " + \
        "; ".join(f"e += {i}" for i in range(n)) + " } } }\n"
