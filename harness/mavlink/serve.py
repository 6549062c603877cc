"""``harness serve``: fly a live aircraft on MAVLink until stopped.

::

    harness serve [CARD] [--speed X] [--out udpout:HOST:PORT ...] [--listen udpin:HOST:PORT ...]
                  [--signing-key FILE] [--tlog FILE] [--telemetry DIR] [--seed N]
                  [--timeline] [--fly-card] [--lockstep] [--flightgear [udp:HOST:PORT]]
                  [--duration S] [--list-cards]

The aircraft starts trimmed at the card's initial conditions (trim flight at 25,000 ft,
Mach 0.9 without a card), piloted: MANUAL_CONTROL moves the sticks. ``--timeline`` keeps
the card's own faults, gyro faults and disturbances while piloted; ``--fly-card`` flies the
whole card (inputs too) and reports its verdict, as MAV_CMD_USER_2 does. ``--lockstep``
flies a frame only once a ground tool (``harness fly``) has released it with
MAV_CMD_USER_5, so the flight does not depend on how fast the ground side runs (see
:mod:`.bridge`); it cannot be combined with ``--fly-card``, which has no ground tool.
``--flightgear`` streams FlightGear native FDM (:mod:`.flightgear`). Ctrl-C (SIGINT) or
SIGTERM ends the run cleanly: the telemetry file is written and the tlog closed. The
``--telemetry`` folder and the ``--tlog`` file are checked before the aircraft is loaded, and
created once it is trimmed and the links open: a refused command is a one-line error, flies
nothing and leaves nothing behind (a card whose condition has no trim is refused so too). Every
event sent as STATUSTEXT is also printed on stdout with the simulated time (``--quiet``
turns that off), among them a peer whose flood fills its input queue (``peer HOST:PORT: N
dropped (flood)``, at most every 5 s). When it stops, ``harness serve`` prints its link
counters and one line per peer heard from: datagrams, messages, datagrams dropped unread.

Links default to ``--out udpout:127.0.0.1:14550`` (where ground stations listen) when no
``--out`` is given; ``--out none`` sends nowhere but to ``--listen`` peers. Every address is
taken as given, so a non-loopback address is used only when the user names one. A
``udpin`` port 0 takes a free port; the chosen address is printed on stdout
(``listening on udpin:127.0.0.1:PORT``).

See :mod:`harness.mavlink` for the protocol (identity, telemetry, parameters, commands).
"""

from __future__ import annotations

import argparse
import contextlib
import signal
import socket
import sys
from pathlib import Path
from types import FrameType
from typing import TYPE_CHECKING

from harness import options
from harness.errors import UserError

from .flightgear import DEFAULT_URL as FLIGHTGEAR_URL
from .flightgear import FlightGearOutput, parse_flightgear
from .links import Endpoint, parse_endpoint, signing_key_option, tlog_option

if TYPE_CHECKING:
    from harness.cards import Card

    from .bridge import Bridge
    from .vehicle import Vehicle

DEFAULT_OUT = "udpout:127.0.0.1:14550"


def configure(parser: argparse.ArgumentParser) -> None:
    """Declare the arguments of ``harness serve`` on the subcommand's ``parser``."""
    parser.add_argument("card", nargs="?", help="card file or shipped card name (default: trim)")
    parser.add_argument("--speed", type=options.positive, default=1.0,
                        help="simulated seconds per wall-clock second (default 1)")
    parser.add_argument("--out", action="append", default=None, metavar="udpout:HOST:PORT",
                        help=f"send telemetry there (repeatable; default {DEFAULT_OUT}; "
                             "'none' for no default)")
    parser.add_argument("--listen", action="append", default=[], metavar="udpin:HOST:PORT",
                        help="listen there and answer every peer (repeatable; port 0: any)")
    parser.add_argument("--signing-key", type=Path, metavar="FILE",
                        help="MAVLink 2 signing key: 32 bytes, 64 hex digits or a passphrase")
    parser.add_argument("--tlog", type=Path, metavar="FILE",
                        help="write every packet sent and received to this .tlog")
    parser.add_argument("--telemetry", type=Path, metavar="DIR",
                        help="write DIR/telemetry.parquet (one row per control frame)")
    parser.add_argument("--seed", type=options.seed, default=None,
                        help="run seed, 0..2^32-1 (default: the card's)")
    parser.add_argument("--timeline", action="store_true",
                        help="keep the card's faults and disturbances while piloted")
    parser.add_argument("--fly-card", action="store_true",
                        help="fly the card's own inputs and timeline, then report the verdict")
    parser.add_argument("--lockstep", action="store_true",
                        help="fly a frame only when a ground tool (harness fly) released it")
    parser.add_argument("--flightgear", nargs="?", const=None, default=False,
                        metavar="udp:HOST:PORT",
                        help="stream FlightGear native FDM there (default udp:127.0.0.1:5500)")
    parser.add_argument("--duration", type=options.positive, default=None, metavar="S",
                        help="stop after S simulated seconds (default: until stopped)")
    parser.add_argument("--quiet", action="store_true",
                        help="do not print events (the STATUSTEXT messages) on stdout")
    parser.add_argument("--list-cards", action="store_true",
                        help="print the card numbers of MAV_CMD_USER_1/2 and exit")


def _endpoints(args: argparse.Namespace) -> list[Endpoint]:
    outs = args.out if args.out is not None else [DEFAULT_OUT]
    urls = [u for u in outs if u.strip().lower() != "none"] + list(args.listen)
    if not urls:
        raise UserError("no links: give --out or --listen")
    endpoints = []
    for url in urls:
        try:
            ep = parse_endpoint(url)
        except ValueError as exc:
            raise UserError(str(exc)) from None
        endpoints.append(ep)
    for ep, url in zip(endpoints, urls, strict=True):
        if url in args.listen and ep.mode != "udpin":
            raise UserError(f"--listen {url}: expected udpin:HOST:PORT")
        if url not in args.listen and ep.mode != "udpout":
            raise UserError(f"--out {url}: expected udpout:HOST:PORT")
    return endpoints


def _load_card(name: str | None) -> Card | None:
    # start-up time: `harness serve --help` and its argument errors load no card schema
    from harness.core.cards import load_named_card  # noqa: PLC0415

    return None if name is None else load_named_card(name)[1]  # CardError is a UserError


def list_cards() -> list[str]:
    """Lines ``k name`` of the shipped cards, numbered as MAV_CMD_USER_1/2 take them."""
    # start-up time: the card schema only when the cards are listed
    from harness.cards import shipped_cards  # noqa: PLC0415

    lines = ["0 the card given to harness serve (or trim flight)"]
    lines += [f"{k} {name}" for k, name in enumerate(shipped_cards(), start=1)]
    return lines


def _flightgear(value: str | None | bool) -> FlightGearOutput | None:
    """The ``--flightgear`` stream (False: option not given; None: given without a value)."""
    if value is False:
        return None
    url = FLIGHTGEAR_URL if value is None else str(value)
    try:
        host, port = parse_flightgear(url)
        address = socket.gethostbyname(host)  # JSBSim would send nowhere, silently
    except ValueError as exc:
        raise UserError(f"--flightgear: {exc}") from None
    except OSError as exc:
        raise UserError(f"--flightgear {url}: cannot resolve {host}: {exc}") from None
    return FlightGearOutput(address, port)


def _vehicle(args: argparse.Namespace, card: Card | None,
             flightgear: FlightGearOutput | None) -> Vehicle:
    """The vehicle, trimmed at the card's initial conditions (no trim there is bad input)."""
    # start-up time: JSBSim only when the vehicle is built
    from harness.core.loop import ConfigError  # noqa: PLC0415

    # start-up time: JSBSim only when the vehicle is built
    from harness.core.sim import SimulationError  # noqa: PLC0415

    # start-up time: JSBSim only when the vehicle is built
    from .vehicle import Vehicle  # noqa: PLC0415

    outputs = () if flightgear is None else (flightgear.path,)
    try:
        return Vehicle(card, seed=args.seed, timeline=args.timeline, fly_card=args.fly_card,
                       sim_outputs=outputs)
    except (ConfigError, SimulationError) as exc:
        raise UserError(f"{args.card or 'trim flight'}: {exc}") from None


def _start(args: argparse.Namespace, vehicle: Vehicle, endpoints: list[Endpoint],
           key: bytes | None) -> Bridge:
    """Create the ``--telemetry`` folder and the ``--tlog``, open the links: the bridge.

    Both were checked before the vehicle was loaded; when the links cannot be opened, what
    was created here is removed again (a refused command leaves nothing behind).
    """
    # start-up time: only when the bridge starts
    from harness.core.outdir import make_out_dir, remove_made_dirs  # noqa: PLC0415

    # start-up time: the bridge (pymavlink) only when it starts
    from .bridge import Bridge, BridgeOptions  # noqa: PLC0415

    made = make_out_dir(args.telemetry) if args.telemetry is not None else []
    tlog = tlog_option(args.tlog)
    options = BridgeOptions(endpoints=endpoints, speed=args.speed, signing_key=key,
                            tlog=tlog, telemetry_dir=args.telemetry, lockstep=args.lockstep)

    def echo(boot_s: float, _severity: int, text: str) -> None:
        print(f"[{boot_s:9.2f} s] {text}", flush=True)

    try:
        return Bridge(vehicle, options, on_text=None if args.quiet else echo)
    except OSError as exc:
        if tlog is not None:
            tlog.close()
            Path(args.tlog).unlink(missing_ok=True)
        remove_made_dirs(made)
        raise UserError(f"cannot open links: {exc}") from None
    except BaseException:
        if tlog is not None:
            tlog.close()
        raise


def _close(bridge: Bridge, telemetry_dir: Path | None) -> None:
    """Close the bridge; a telemetry file that cannot be written is one line, not a crash."""
    # start-up time: pyarrow only when telemetry is written
    from harness.core.record import TELEMETRY_FILE  # noqa: PLC0415

    try:
        bridge.close()
    except OSError as exc:
        raise UserError(f"--telemetry {telemetry_dir}: {TELEMETRY_FILE} not written: {exc}") \
            from None


def main(args: argparse.Namespace) -> int:
    """Run ``harness serve`` with the parsed ``args``."""
    if args.list_cards:
        print("\n".join(list_cards()))
        return 0
    if args.fly_card and args.card is None:
        raise UserError("--fly-card needs a CARD")
    if args.fly_card and args.lockstep:
        raise UserError("--lockstep waits for a ground tool to release every frame; "
                        "--fly-card flies without one")
    # start-up time: only after the arguments are checked
    from harness.core.outdir import FolderLock, check_new_file, check_out_dir  # noqa: PLC0415

    endpoints = _endpoints(args)
    card = _load_card(args.card)
    key = signing_key_option(args.signing_key)
    if args.telemetry is not None:
        check_out_dir(args.telemetry, "--telemetry")  # an OutputFolderError is a UserError
    if args.tlog is not None:
        check_new_file(args.tlog, "--tlog")
    with contextlib.ExitStack() as held:
        if args.telemetry is not None:  # one writer per folder, as harness run
            held.enter_context(FolderLock(args.telemetry, "harness serve"))
        return _serve(args, endpoints, card, key)


def _compile_law_before_the_link() -> None:
    """Compile the shipped laws here unless the cache holds them: compiled in the first
    frame instead, they would hold the vehicle's loop (and its heartbeats) for the compile,
    about 20 s of CPU, and a ground station would see the link lost."""
    # start-up time: the flight layer only once the arguments are checked
    from harness.flight.compiled import compile_law_saying  # noqa: PLC0415

    compile_law_saying("the link opens", sys.stdout, in_memory=True)


def _serve(args: argparse.Namespace, endpoints: list[Endpoint], card: Card | None,
           key: bytes | None) -> int:
    """Fly the bridge until stopped (``main`` once the arguments are checked)."""
    _compile_law_before_the_link()
    flightgear = _flightgear(args.flightgear)
    try:
        vehicle = _vehicle(args, card, flightgear)
        bridge = _start(args, vehicle, endpoints, key)
    except BaseException:
        if flightgear is not None:
            flightgear.close()
        raise
    telemetry_dir = args.telemetry

    stop = {"now": False}

    def _stop(_signum: int, _frame: FrameType | None) -> None:
        stop["now"] = True

    old = {s: signal.signal(s, _stop) for s in (signal.SIGINT, signal.SIGTERM)}
    try:
        for link in bridge.radio.links:
            ep = link.endpoint
            if ep.mode == "udpin":
                print(f"listening on udpin:{ep.host}:{link.local_port}")
            else:
                print(f"sending to {ep}")
        if flightgear is not None:
            print(f"FlightGear native FDM to {flightgear}")
        print(f"flying {vehicle.card.name} at speed {args.speed:g}"
              + (" (signed)" if key is not None else "")
              + (" in lockstep" if args.lockstep else ""))
        sys.stdout.flush()
        max_frames = None
        if args.duration is not None:
            max_frames = max(1, round(args.duration / vehicle.frame_dt_s))
        bridge.run(lambda: stop["now"], max_frames=max_frames)
    finally:
        for s, handler in old.items():
            signal.signal(s, handler)
        try:
            _close(bridge, telemetry_dir)
        finally:
            if flightgear is not None:
                flightgear.close()
    stats = bridge.radio.stats()
    print(f"stopped after {vehicle.boot_us * 1e-6:.2f} s simulated: {stats.received} received, "
          f"{stats.dropped} dropped, {stats.refused} refused, {stats.sent} sent")
    for line in bridge.peer_lines():
        print(line)
    return 0
