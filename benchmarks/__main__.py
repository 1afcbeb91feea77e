"""``python -m benchmarks NAME [ARGS]``: run the benchmark ``benchmarks/NAME.py``;
``python -m benchmarks`` lists them with their first line."""

from __future__ import annotations

import ast
import importlib
import os
import sys

HERE = os.path.dirname(os.path.abspath(__file__))


def available() -> dict[str, str]:
    """Every benchmark's name and the first line of its docstring (read, not imported)."""
    out = {}
    for fname in sorted(os.listdir(HERE)):
        if fname.endswith(".py") and not fname.startswith("_"):
            with open(os.path.join(HERE, fname), encoding="utf-8") as fh:
                doc = ast.get_docstring(ast.parse(fh.read())) or ""
            out[fname[:-3]] = doc.split("\n\n")[0].replace("\n", " ")
    return out


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else list(argv)
    names = available()
    if not argv or argv[0] in ("-h", "--help", "list"):
        width = max(map(len, names))
        print("usage: python -m benchmarks NAME [ARGS]   (NAME --help for its options)\n")
        for name, doc in names.items():
            print(f"  {name:<{width}}  {doc}")
        return 0
    name, args = argv[0], argv[1:]
    if name.endswith(".py"):
        name = os.path.basename(name)[:-3]
    if name not in names:
        raise SystemExit(f"no benchmark named {argv[0]!r}; `python -m benchmarks` lists the "
                         f"{len(names)} there are")
    module = importlib.import_module(f"benchmarks.{name}")
    # the benchmark reads its options and names its command (benchmarks._common.command)
    # from sys.argv, as when it runs as `python -m benchmarks.NAME`
    sys.argv = [module.__file__, *args]
    rc = module.main()
    return int(rc or 0)


if __name__ == "__main__":
    sys.exit(main())
