"""The ``railstab`` command's entry point, kept outside the package.

Importing railstab (numpy, scipy) takes about half a second; a Ctrl-C in
that time would end in a Python traceback, because the handler of
:func:`railstab.cli.main` is not running yet.  This module imports nothing
heavy before it can catch the interrupt.
"""

import sys


def main() -> None:
    """Console-script entry point: :func:`railstab.cli.main_entry`, with an
    interrupt during its import reported as the command reports one later."""
    try:
        from railstab.cli import main_entry
    except KeyboardInterrupt:
        sys.stderr.write("railstab: interrupted: stopped by the user\n")
        sys.exit(130)
    main_entry()
