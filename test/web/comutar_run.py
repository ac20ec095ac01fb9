"""A `comutar sim --processes --http 0` run for the dashboard's tests: started in a session of its
own, its dispatcher's URL read from its log, stopped with SIGTERM (SIGKILL after 20 s)."""
import os
import re
import signal
import subprocess
import time


class Run:
    def __init__(self, comutar, scenario, domain, work, *extra):
        self.log = os.path.join(work, "sim.log")
        with open(self.log, "w", encoding="utf-8") as out:
            self.proc = subprocess.Popen([comutar, "sim", scenario, "--processes", "--speed", "2", "-d", str(domain),
                                          "-o", os.path.join(work, "out"), "--no-images", "--http", "0", *extra],
                                         stdout=out, stderr=subprocess.STDOUT, start_new_session=True)

    def url(self, timeout=60):
        """The dispatcher's http://127.0.0.1:PORT, or None if it said none within `timeout` s."""
        deadline = time.time() + timeout
        while time.time() < deadline:
            with open(self.log, encoding="utf-8", errors="replace") as f:
                m = re.search(r"HTTP on (http://127\.0\.0\.1:\d+)/", f.read())
            if m:
                return m.group(1)
            if self.proc.poll() is not None:
                return None
            time.sleep(0.2)
        return None

    def tail(self, chars=6000):
        with open(self.log, encoding="utf-8", errors="replace") as f:
            return f.read()[-chars:]

    def stop(self):
        if self.proc.poll() is None:
            os.killpg(self.proc.pid, signal.SIGTERM)
            try:
                self.proc.wait(timeout=20)
            except subprocess.TimeoutExpired:
                os.killpg(self.proc.pid, signal.SIGKILL)
