"""Test-wide settings.

Native code (``BONDLIFT_JIT``) is off unless the caller sets it: every compile would
otherwise call the C compiler, about a second each; the tests that exercise native code
ask for it explicitly. Their compiled libraries go to a cache folder of this test run
(``BONDLIFT_CACHE``), removed at the end, so the suite neither reads nor fills the
user's cache and works where the home folder is read-only.
"""

import atexit
import os
import shutil
import tempfile

os.environ.setdefault("BONDLIFT_JIT", "0")
if "BONDLIFT_CACHE" not in os.environ:
    _cache = tempfile.mkdtemp(prefix="bondlift-test-cache-")
    atexit.register(shutil.rmtree, _cache, ignore_errors=True)
    os.environ["BONDLIFT_CACHE"] = _cache
