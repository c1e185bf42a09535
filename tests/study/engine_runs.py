"""Study engines run in a child process for the tests (``python engine_runs.py MODE ...``).

Dask's LocalCluster, a Client and process pools leave threads and state in the process that
starts them; the tests run them here, so that the test process stays as it was (a later
test sends itself SIGINT). Prints one JSON document on stdout.
"""

from __future__ import annotations

import json
import sys
import time


def rows(study: str, engine: str) -> object:
    from coordspace.study import open_executor, run_study

    options = {"dask": {"workers": 2, "dask": True}, "processes": {"workers": 2}}[engine]
    with open_executor(**options) as executor:
        return list(run_study(study, executor).rows)


def interrupt() -> object:
    from concurrent.futures.process import BrokenProcessPool

    from coordspace.study import open_executor

    try:
        with open_executor(workers=2) as pool:
            running = pool.submit(time.sleep, 30)
            while not running.running():
                time.sleep(0.05)
            workers = list(pool._processes.values())
            raise KeyboardInterrupt
    except KeyboardInterrupt:
        pass
    deadline = time.monotonic() + 10  # the pool's own thread reaps them too: poll
    while any(p.is_alive() for p in workers) and time.monotonic() < deadline:
        time.sleep(0.05)
    return {"alive": [p.is_alive() for p in workers],
            "broken": isinstance(running.exception(), BrokenProcessPool)}


def unreachable(study: str) -> object:
    import contextlib
    import io

    import coordspace.study.engines as engines
    from coordspace.cli import main

    engines._CONNECT_TIMEOUT = 1
    err = io.StringIO()
    with contextlib.redirect_stderr(err):
        code = main(["study", study, "-o", "unused", "--scheduler", "tcp://127.0.0.1:9"])
    return {"code": code, "stderr": err.getvalue()}


if __name__ == "__main__":
    mode, *args = sys.argv[1:]
    found = {"rows": rows, "interrupt": interrupt, "unreachable": unreachable}[mode](*args)
    print(json.dumps(found))
