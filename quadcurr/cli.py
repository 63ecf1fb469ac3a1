"""``quadcurr <command> [hydra overrides]``.

Hydra has no subcommands, so the command name is taken off ``sys.argv`` and the rest goes to
that command's ``@hydra.main``: overrides, ``-m``, ``--cfg job`` and ``--help`` all work.
"""

from __future__ import annotations

import importlib
import sys

COMMANDS = {
    "train": "train a curriculum: quadcurr train curriculum=three_stage",
    "evaluate": "score a controller: quadcurr evaluate [policy=RUN_DIR|crazyflie|paper] [scenario=robust|inspection|disturbance|mismatch]",
    "export": "the controller as C for the Crazyflie or ONNX: quadcurr export [policy=RUN_DIR|crazyflie|paper] format=c|onnx [out=DIR]",
    "frontier": "success against the vehicles' spread per controller and rate: quadcurr frontier [policy=RUN_DIR] [scenario.trials=N]",
    "compare": "Table II and ECR curves over seeds from MLflow: quadcurr compare [sweep=NAME]",
    "bench": "simulator throughput and backend agreement as JSON: quadcurr bench [out=FILE]",
}

USAGE = (
    "usage: quadcurr <command> [overrides]\n\ncommands:\n"
    + "\n".join(f"  {name:<9} {text}" for name, text in COMMANDS.items())
    + "\n\nquadcurr <command> --help lists every config group and its options."
)


def _flags_to_overrides(args: list[str], flags: tuple[str, ...]) -> list[str]:
    """``--out FILE`` / ``--out=FILE`` (the older spelling) become the Hydra override ``out=FILE``."""
    out: list[str] = []
    it = iter(args)
    for arg in it:
        name, eq, value = arg.partition("=")
        if name.startswith("--") and name[2:] in flags:
            if not eq:
                value = next(it, "")
                if not value:
                    raise SystemExit(f"quadcurr: {name} needs a value")
            out.append(f"{name[2:]}={value}")
        else:
            out.append(arg)
    return out


def _resume_in_place(args: list[str]) -> list[str]:
    """``resume=DIR`` continues DIR, so Hydra's own files (train.log) go there too instead of
    into a fresh, otherwise empty run directory."""
    resume = next((a.split("=", 1)[1] for a in args if a.startswith("resume=")), "")
    if resume and resume != "null" and not any(a.startswith("hydra.run.dir=") for a in args):
        return [*args, f"hydra.run.dir={resume}"]
    return args


def main(argv: list[str] | None = None) -> None:
    args = list(sys.argv[1:] if argv is None else argv)
    if not args or args[0] in ("-h", "--help", "help"):
        print(USAGE)
        return
    command = args.pop(0)
    if command not in COMMANDS:
        print(f"quadcurr: unknown command '{command}'\n\n{USAGE}", file=sys.stderr)
        raise SystemExit(2)
    if command == "bench":
        args = _flags_to_overrides(args, ("out",))
    if command == "train":
        args = _resume_in_place(args)
    module = importlib.import_module(f"quadcurr.commands.{command}")
    sys.argv = [f"quadcurr {command}", *args]
    module.main()


if __name__ == "__main__":
    main()
