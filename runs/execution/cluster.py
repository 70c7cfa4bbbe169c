"""A Dask cluster as the executor of many trials (``--scheduler ADDRESS``).

The address is checked and the scheduler reached before any work starts and
before any output folder is made, within seconds: an address nobody answers
at is a one-line error naming it, not a run that fails after its folders
exist.
"""

from __future__ import annotations

import asyncio
import concurrent.futures as cf
import contextlib
import socket
import time

from runs.errors import UserError

__all__ = ["CONNECT_S", "check_scheduler", "dask_executor"]

#: How long reaching the scheduler may take (the TCP connection and Dask's handshake).
CONNECT_S = 2.0
_SCHEMES = ("tcp", "tls", "ws", "wss", "ucx")


def check_scheduler(scheduler: str) -> None:
    """A one-line error for an address Dask cannot parse, for dask distributed
    missing, or for a scheduler that does not answer at the address."""
    scheme, host, port = _parsed(scheduler)
    if scheme == "inproc":  # a cluster inside this process (tests, notebooks)
        return
    _distributed()
    _reach(scheduler, scheme, host, port)


def _parsed(scheduler):
    bad = UserError(f"--scheduler must be an address like tcp://host:8786, got {scheduler!r}")
    if not isinstance(scheduler, str) or "://" not in scheduler:
        raise bad
    scheme, rest = scheduler.split("://", 1)
    if scheme == "inproc":
        return scheme, None, None
    host, _, port = rest.rpartition(":")
    if scheme not in _SCHEMES or not host or not port.isdigit() or not 0 < int(port) < 65536:
        raise bad
    return scheme, host.strip("[]"), int(port)


def _distributed():
    try:
        import distributed
    except ImportError:
        raise UserError("--scheduler needs dask distributed: "
                        "python -m pip install -e '.[distributed]'") from None
    return distributed


def _reach(scheduler, scheme, host, port) -> None:
    unreachable = f"cannot reach the Dask scheduler {scheduler!r}"
    deadline = time.monotonic() + CONNECT_S
    if scheme != "ucx":  # the others run over TCP: a closed port is refused at once
        try:
            socket.create_connection((host, port), timeout=CONNECT_S).close()
        except OSError as error:
            raise UserError(f"{unreachable}: {error.strerror or error}") from None
    # Dask's own handshake, on a loop of its own (the caller may be running one)
    timeout = max(0.5, deadline - time.monotonic())
    with cf.ThreadPoolExecutor(1) as thread:
        try:
            thread.submit(asyncio.run, _handshake(scheduler, timeout)).result()
        except TimeoutError:  # a port that takes connections and says nothing
            raise UserError(f"{unreachable}: no answer within {CONNECT_S:g} s") from None
        except (OSError, TypeError) as error:  # refused; a TLS setting missing
            raise UserError(f"{unreachable}: {error}") from None
        except Exception:  # something answers there, in another protocol
            raise UserError(f"{unreachable}: what answers there is not a Dask "
                            f"scheduler") from None


async def _handshake(scheduler, timeout: float) -> None:
    from distributed.comm import connect
    from distributed.security import Security

    # connect's own timeout covers the connection, not the handshake after it
    comm = await asyncio.wait_for(
        connect(scheduler, timeout=timeout, **Security().get_connection_args("client")),
        timeout)
    await comm.close()


@contextlib.contextmanager
def dask_executor(scheduler: str):
    """The cluster's concurrent.futures executor; on any exception (Ctrl-C
    included) every future still on the cluster is cancelled."""
    check_scheduler(scheduler)
    distributed = _distributed()
    try:
        client = distributed.Client(scheduler, timeout=f"{CONNECT_S:g}s")
    except (OSError, TimeoutError, ValueError) as error:
        raise UserError(f"cannot reach the Dask scheduler {scheduler!r}: {error}") from None
    pool = client.get_executor()
    try:
        yield pool
    except BaseException:
        pool.shutdown(wait=False)  # cancels every future still on the cluster
        raise
    finally:
        client.close()
