"""Write the grammar as a property list, the `.tmLanguage` that Sublime Text and TextMate read
(VS Code and GitHub's Linguist read the JSON as it is).

    python editors/textmate/to_plist.py OUT.tmLanguage
"""

from __future__ import annotations

import json
import plistlib
import sys
from pathlib import Path

GRAMMAR = Path(__file__).resolve().parent / "react.tmLanguage.json"


def main(argv: list[str] | None = None) -> int:
    args = sys.argv[1:] if argv is None else argv
    if len(args) != 1 or args[0].startswith("-"):
        print("usage: python editors/textmate/to_plist.py OUT.tmLanguage", file=sys.stderr)
        return 2
    from reactc.driver import UsageError
    from reactc.files import write_whole

    grammar = json.loads(GRAMMAR.read_text(encoding="utf-8"))
    grammar.pop("$schema", None)  # a hint for JSON editors, nothing to a plist reader
    try:
        write_whole(args[0], plistlib.dumps(grammar, sort_keys=False))
    except UsageError as e:
        print(f"error: {e}", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
