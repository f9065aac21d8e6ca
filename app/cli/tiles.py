"""``rsoplan tiles prepare``: the offline map prepared at home from the command line, as the
"Prepare offline map" page does (docs/launch-day.md): the tiles over a saved assessment's
zones (``--assessment``), a saved plan's latest assessment (``--plan``) or a box
(``--bounds W,S,E,N``), fetched politely from ``--url`` (default RSO_TILE_URL) into the
MBTiles file beside the database (``--db``), with a progress bar on stderr (``--quiet``: none).

Exit 2 on a bad input (naming it), 3 when the tile server refuses or keeps failing (the
tiles fetched so far are kept: run the same command again to resume).
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path
from typing import Any

from app.cli.common import load_settings, progress_bar
from app.errors import PlanError, ServiceUnavailable
from app.services import tiles_prepare
from app.services.tiles_area import DEFAULT_MARGIN_M, target_for
from app.store import Store


def _bounds(text: str) -> list[float]:
    try:
        values = [float(v) for v in text.split(",")]
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r}: west,south,east,north in degrees") from None
    if len(values) != 4:
        raise argparse.ArgumentTypeError(f"{text!r}: four numbers, west,south,east,north")
    return values


def _prepare(args: argparse.Namespace) -> None:
    settings = load_settings(**({"db_path": Path(args.db)} if args.db else {}))
    url = tiles_prepare.check_url(args.url or settings.tile_url)
    rate = settings.tile_rate if args.rate is None else args.rate
    if not (0 < rate <= 50):
        raise PlanError.single("--rate", f"{rate:g}: requests per second, above 0 and at most 50")
    cap = settings.tile_max_count if args.max_tiles is None else args.max_tiles
    attribution = settings.tile_attribution if args.attribution is None else args.attribution
    store = Store.open(settings.db_path)
    try:
        target = target_for(
            store,
            cap,
            assessment_id=args.assessment,
            plan_id=args.plan,
            bounds=args.bounds,
            minzoom=args.minzoom,
            maxzoom=args.maxzoom,
            margin_m=args.margin_m,
        )
    finally:
        store.close()
    progress = None if args.quiet else progress_bar("tiles", ",")
    try:
        result = tiles_prepare.prepare(
            settings.db_path,
            target.tile_set,
            url_template=url,
            attribution=attribution,
            rate_per_s=rate,
            name=args.name or target.name,
            progress=progress,
        )
    except tiles_prepare.FetchFailed as exc:
        raise ServiceUnavailable(str(exc)) from exc
    finally:
        if progress is not None:
            print(file=sys.stderr)
    out: dict[str, Any] = {"tiles": target.tile_set.as_dict(), **result.as_dict()}
    print(json.dumps(out, indent=1))


def add_parser(sub: Any) -> None:
    """``rsoplan tiles ...`` on the main parser's subcommands."""
    tiles = sub.add_parser("tiles", help="the offline map: prepare it from a tile server")
    what = tiles.add_subparsers(dest="tiles_command", required=True)
    prep = what.add_parser(
        "prepare",
        help="fetch the tiles over a flight's zones into the offline map (MBTiles)",
        description=__doc__,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    area = prep.add_mutually_exclusive_group(required=True)
    area.add_argument("--assessment", default=None, help="a saved assessment's id")
    area.add_argument("--plan", default=None, help="a saved plan's id (its latest assessment)")
    area.add_argument(
        "--bounds",
        type=_bounds,
        default=None,
        help="W,S,E,N in degrees (write --bounds=-2.6,... when west is negative)",
    )
    prep.add_argument("--minzoom", type=int, default=None, help="lowest zoom (default 0)")
    prep.add_argument(
        "--maxzoom", type=int, default=None, help="deepest zoom (default: near 600 tiles)"
    )
    prep.add_argument(
        "--margin-m", type=float, default=DEFAULT_MARGIN_M, help="around the zones (m)"
    )
    prep.add_argument("--url", default=None, help="tile URL template (default RSO_TILE_URL)")
    prep.add_argument("--attribution", default=None, help="default RSO_TILE_ATTRIBUTION")
    prep.add_argument("--rate", type=float, default=None, help="requests/s (RSO_TILE_RATE)")
    prep.add_argument("--max-tiles", type=int, default=None, help="cap (RSO_TILE_MAX_COUNT)")
    prep.add_argument("--name", default=None, help="the map's name (default the plan's)")
    prep.add_argument("--db", metavar="FILE", default=None, help="SQLite file (RSO_DB_PATH)")
    prep.add_argument("--quiet", action="store_true", help="no progress bar")
    prep.set_defaults(func=_prepare)
