"""Shared by the Python tests that start `confgate node` processes."""
import os
import tempfile
import unittest


def finish_all(test, procs, timeout=60):
    """Waits for every process; each must exit 0 (its output is the failure
    message). Whatever is still running afterwards is killed, so a failing
    test never leaves nodes behind."""
    try:
        for p in procs:
            out, _ = p.communicate(timeout=timeout)
            test.assertEqual(p.returncode, 0, out)
    finally:
        for p in procs:
            if p.poll() is None:
                p.kill()
                p.wait()


class ProcessTest(unittest.TestCase):
    """A temporary folder per test, and every process a test starts (append
    it to self.procs) killed at its end, passed or failed."""

    def setUp(self):
        self.tmp = tempfile.TemporaryDirectory()
        self.dir = self.tmp.name
        self.procs = []

    def tearDown(self):
        for p in self.procs:
            if p.poll() is None:
                p.kill()
                p.wait()
        self.tmp.cleanup()


def test_domain(first, count, width=1):
    """A DDS domain id for this test: from the block CMake gives the test in
    CONFGATE_TEST_DOMAINS ("first:count", disjoint from every other DDS
    test's, so ctest may run them side by side), else from [first, first +
    count). The process id picks a slot of `width` consecutive ids within
    it, so two runs of the same test rarely meet either."""
    spec = os.environ.get("CONFGATE_TEST_DOMAINS")
    if spec:
        first, count = (int(v) for v in spec.split(":"))
    return first + (os.getpid() % max(1, count // width)) * width
