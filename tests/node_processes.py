"""Shared by the Python tests that start `confgate node` processes."""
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
