"""Runs one pytest suite inside Blender, with the Marionette add-on enabled.

blender -b --factory-startup --python-exit-code 1 --python tests/blender/run_pytest.py -- SUITE_DIR [pytest args]

Any failure (add-on not enabled, a failing test, no test collected) raises, so
--python-exit-code turns it into a non-zero exit status for CTest.
"""
import os
import sys

import addon_utils
import pytest

args = sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else []
if not args:
    raise SystemExit("usage: ... --python run_pytest.py -- SUITE_DIR [pytest args]")
suite, extra = args[0], args[1:]
here = os.path.dirname(os.path.abspath(__file__))

# Enable the add-on the way a user would; an error here means the build is broken.
addon_utils.enable("marionette", default_set=True, handle_error=None)
if not addon_utils.check("marionette")[1]:
    raise RuntimeError("the marionette add-on could not be enabled: is it built and staged?")


class Count:
    def __init__(self):
        self.outcomes = {}

    def pytest_runtest_logreport(self, report):
        if report.when == "call" or (report.when == "setup" and report.outcome != "passed"):
            self.outcomes[report.outcome] = self.outcomes.get(report.outcome, 0) + 1


count = Count()
code = pytest.main([suite, "--rootdir", here, "-p", "no:cacheprovider", "-q", "-ra", *extra],
                   plugins=[count])
ran = sum(count.outcomes.values())
print("marionette: Blender suite %s: %d tests ran (%s)"
      % (os.path.basename(os.path.normpath(suite)), ran,
         ", ".join("%d %s" % (n, k) for k, n in sorted(count.outcomes.items())) or "none"))
if code != 0 or ran == 0:
    raise RuntimeError("Blender suite %s failed (pytest exit code %d)" % (suite, int(code)))
