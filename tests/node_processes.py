"""Shared by the Python tests that start `confgate node` processes."""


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
