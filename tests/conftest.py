"""Test-wide settings.

Native code (``BONDLIFT_JIT``) is off unless the caller sets it: every compile would
otherwise call the C compiler, about a second each; the tests that exercise native code
ask for it explicitly.
"""

import os

os.environ.setdefault("BONDLIFT_JIT", "0")
