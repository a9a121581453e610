"""Rendering on a Dask cluster: a still cut into tiles, an animation into frames, or both.

Every sample is seeded from (pixel, sample index, seed), so a tile rendered on any worker holds
exactly the pixels of that crop of a single-process render, and the assembled image (and the file
written from it) is bit-identical to ``scene.render()`` or ``lucent render``::

    from dask.distributed import Client, LocalCluster
    import lucent.farm

    client = Client(LocalCluster(n_workers=4, threads_per_worker=1))
    image = lucent.farm.render("scene.yaml", client, tiles=16)            # float32 (H, W, 3)
    lucent.farm.render("anim.yaml", client, frames=range(48), output="frames/f_####.png")

The scene may be a path (every worker must see the file and what it includes at the same absolute
path, as on a shared file system), a dict in the YAML format's structure, or a ``lucent.Scene``
(pickled with its source and the geometry added from arrays). Each worker loads a scene and builds
its BVH once, and renders every piece it is given from that. Failed pieces are retried
(``retries``); a piece whose worker dies is rescheduled by Dask. From the shell::

    python -m lucent.farm scene.yaml --scheduler tcp://host:8786 --tiles 16 -o image.png
    lucent-farm anim.yaml --workers 2 --frames 0..47 -o frames/f_####.png

See docs/farm.md.
"""

from __future__ import annotations

import argparse
import collections
import hashlib
import math
import os
import pickle
import re
import sys
import threading
import time

from . import _lucent

__all__ = ["render", "tile_grid", "main"]

# A payload above this is scattered to the workers once instead of travelling with every task.
_SCATTER_BYTES = 1 << 20

# -- worker side ------------------------------------------------------------------------------

# Scenes by (token, frame), most recent last; a worker keeps a few, so that the tiles of one
# frame reuse its BVH and a long animation does not hold every frame.
_scenes: "collections.OrderedDict[tuple, _lucent.Scene]" = collections.OrderedDict()
_KEEP_SCENES = 2
# One render at a time per process: a render already uses all the cores it is given, and a
# scene's BVH is built by its first render.
_lock = threading.Lock()
# Scenes built by this process, for tests and `stats`: how often the cache missed.
builds = 0


def _scene(token, recipe, frame):
    global builds
    key = (token, frame)
    scene = _scenes.get(key)
    if scene is None:
        if isinstance(recipe, bytes):
            recipe = pickle.loads(recipe)
        source, calls = recipe
        scene = _lucent._rebuild(source, calls, frame)
        builds += 1
        _scenes[key] = scene
        while len(_scenes) > _KEEP_SCENES:
            _scenes.popitem(last=False)
    _scenes.move_to_end(key)
    return scene


def _threads(host_threads):
    """Render threads for a piece: this host's cores shared among the task slots of all the
    workers on it (LocalCluster(2 workers) on 2 cores: 1 each; one worker with 1 slot: all)."""
    try:
        cores = len(os.sched_getaffinity(0))
    except AttributeError:
        cores = os.cpu_count() or 1
    try:
        from distributed import get_worker

        worker = get_worker()
        host = _host(worker.address)
        slots = host_threads.get(host) or worker.state.nthreads
    except (ImportError, ValueError, AttributeError):
        slots = 1
    return max(1, cores // max(1, slots))


def _describe(recipe, token, frame, width, height):
    """What the client needs before cutting tiles: the image size and output settings."""
    with _lock:
        try:
            scene = _scene(token, recipe, frame)
        except _lucent.SceneError as error:
            # Returned, not raised: retrying a bad scene cannot help.
            return {"error": error}
        size = scene.render_size(width, height)
        return {"size": size, "output": scene._output_state(), "alpha": scene.alpha}


def _render_piece(recipe, token, frame, region, options, host_threads):
    with _lock:
        try:
            scene = _scene(token, recipe, frame)
        except _lucent.SceneError as error:
            return {"error": error}
        threads = options.get("threads") or _threads(host_threads)
        kwargs = {k: v for k, v in options.items() if k != "threads"}
        started = time.perf_counter()
        result = scene.render(
            region=region,
            threads=threads,
            aovs=["alpha"] if scene.alpha else None,
            **kwargs,
        )
        seconds = time.perf_counter() - started
    image, alpha = (result[0], result[1]["alpha"]) if isinstance(result, tuple) else (result, None)
    return {"frame": frame, "region": region, "image": image, "alpha": alpha, "seconds": seconds}


def _host(address):
    match = re.match(r"^[a-z]+://\[?([^\]]*?)\]?:\d+$", address)
    return match.group(1) if match else address


# -- client side ------------------------------------------------------------------------------


def tile_grid(width, height, tiles):
    """The regions (x0, y0, x1, y1) of `tiles` tiles: an int N (a grid of N tiles whose cells
    are closest to square) or (columns, rows). Rows top to bottom, columns left to right."""
    if isinstance(tiles, int):
        if tiles < 1:
            raise ValueError(f"tiles must be at least 1, not {tiles}")
        best = None
        for columns in range(1, tiles + 1):
            if tiles % columns:
                continue
            rows = tiles // columns
            # How far a cell's aspect ratio is from square (log scale).
            cell = (width / columns) / (height / rows)
            badness = abs(math.log(cell))
            if best is None or badness < best[0]:
                best = (badness, columns, rows)
        _, columns, rows = best
    else:
        columns, rows = tiles
    if not (1 <= columns <= width and 1 <= rows <= height):
        raise ValueError(
            f"{columns} x {rows} tiles do not fit a {width} x {height} image (at least a pixel each)"
        )
    xs = [width * i // columns for i in range(columns + 1)]
    ys = [height * j // rows for j in range(rows + 1)]
    return [(xs[i], ys[j], xs[i + 1], ys[j + 1]) for j in range(rows) for i in range(columns)]


def _recipe_of(scene):
    """(recipe, token): how workers build the scene, and a key for their caches that changes
    when the scene does."""
    if isinstance(scene, _lucent.Scene):
        recipe = scene._recipe()
    elif isinstance(scene, dict):
        recipe = _lucent.Scene.from_dict(scene)._recipe()
    elif isinstance(scene, (str, os.PathLike)):
        path = os.path.abspath(os.fspath(scene))
        if not os.path.isfile(path):
            raise FileNotFoundError(f"{path}: no such scene file")
        recipe = (("file", path, None), [])
    else:
        raise TypeError(
            f"scene must be a path, a dict or a lucent.Scene, not {type(scene).__name__}"
        )
    data = pickle.dumps(recipe, protocol=pickle.HIGHEST_PROTOCOL)
    digest = hashlib.sha256(data)
    source = recipe[0]
    if source[0] == "file":
        # A changed file must not be served from a worker's cache.
        stat = os.stat(source[1])
        digest.update(f"{stat.st_size} {stat.st_mtime_ns}".encode())
    return data, digest.hexdigest()


def _frame_path(pattern, frame):
    """`pattern` with its last run of #'s replaced by the zero-padded frame number."""
    head, name = os.path.split(os.fspath(pattern))
    runs = list(re.finditer(r"#+", name))
    if not runs:
        return None
    run = runs[-1]
    number = str(frame).zfill(run.end() - run.start())
    return os.path.join(head, name[: run.start()] + number + name[run.end() :])


def render(
    scene,
    client=None,
    *,
    tiles=1,
    frames=None,
    width=None,
    height=None,
    spp=None,
    max_depth=None,
    seed=0,
    threads=None,
    integrator=None,
    clamp=None,
    output=None,
    retries=3,
    progress=None,
):
    """Renders `scene` on the Dask cluster of `client` (a ``distributed.Client``; None starts a
    LocalCluster with one single-threaded worker per core for this call).

    - `scene`: a scene file path (the same absolute path on every worker), a dict in the YAML
      format's structure, or a ``lucent.Scene``.
    - `tiles`: pieces per image, an int N or (columns, rows); `frames`: frame numbers of an
      animation (an iterable such as ``range(0, 48)``), None for a still. Every frame is cut
      into the same tiles; each (frame, tile) is one task.
    - `width`, `height`, `spp`, `max_depth`, `seed`, `integrator` ("whitted" or "path"),
      `clamp`: as for ``Scene.render``. `threads`: render
      threads per task (default: the host's cores shared among its workers' task slots).
    - `output`: a path to write the image to, with the scene's output settings (for `frames`, a
      pattern whose run of #'s becomes the frame number: ``frame_####.png``). Files are written
      as their frames complete, each whole or not at all.
    - `retries`: times a failed task is tried again; `progress(done, total)`: called on this
      thread as pieces arrive.

    Returns the linear float32 (H, W, 3) image of a still, or a list with one per frame; with
    `output`, the path or list of paths written instead. The pixels, and the files, are those of
    a single-process render bit for bit.
    """
    try:
        from distributed import Client, LocalCluster, as_completed
    except ImportError as error:
        raise ImportError(
            "lucent.farm needs dask.distributed: python3 -m pip install 'dask[distributed]'"
        ) from error

    if client is None:
        try:
            cores = len(os.sched_getaffinity(0))
        except AttributeError:
            cores = os.cpu_count() or 1
        with LocalCluster(
            n_workers=cores, threads_per_worker=1, processes=True, dashboard_address=None
        ) as cluster, Client(cluster) as own_client:
            return render(
                scene,
                own_client,
                tiles=tiles,
                frames=frames,
                width=width,
                height=height,
                spp=spp,
                max_depth=max_depth,
                seed=seed,
                threads=threads,
                integrator=integrator,
                clamp=clamp,
                output=output,
                retries=retries,
                progress=progress,
            )

    still = frames is None
    frame_list = [None] if still else [int(f) for f in frames]
    if not frame_list:
        raise ValueError("frames is empty")
    if len(set(frame_list)) != len(frame_list):
        raise ValueError("frames lists a frame twice")
    if any(f is not None and f < 0 for f in frame_list):
        raise ValueError("frame numbers are 0 or more")
    outputs = None
    if output is not None:
        if still:
            outputs = {None: os.fspath(output)}
        else:
            outputs = {f: _frame_path(output, f) for f in frame_list}
            if len(frame_list) > 1 and None in outputs.values():
                raise ValueError(
                    f"{len(frame_list)} frames need #'s in the output name for the frame number "
                    f"(e.g. frame_####.png): {os.fspath(output)} has none"
                )
            outputs = {f: p or os.fspath(output) for f, p in outputs.items()}

    data, token = _recipe_of(scene)
    payload = (
        client.scatter(data, broadcast=True, hash=False) if len(data) > _SCATTER_BYTES else data
    )
    host_threads = collections.Counter()
    for address, info in client.scheduler_info()["workers"].items():
        host_threads[_host(address)] += info.get("nthreads", 1)
    options = {"spp": spp, "max_depth": max_depth, "seed": seed, "threads": threads}
    options["integrator"], options["clamp"] = integrator, clamp
    options["width"], options["height"] = width, height

    # The size and output settings, from a worker (which keeps the scene for its first piece).
    first = frame_list[0]
    info = client.submit(
        _describe, payload, token, first, width, height, pure=False, retries=retries
    ).result()
    if "error" in info:
        raise info["error"]
    full_width, full_height = info["size"]
    regions = tile_grid(full_width, full_height, tiles)
    options["width"], options["height"] = full_width, full_height

    futures = []
    for frame in frame_list:
        for region in regions:
            futures.append(
                client.submit(
                    _render_piece,
                    payload,
                    token,
                    frame,
                    region,
                    options,
                    dict(host_threads),
                    pure=False,
                    retries=retries,
                    key=f"lucent-piece-{token[:12]}-{frame}-{'-'.join(map(str, region))}-{time.time_ns()}",
                )
            )

    import numpy

    images = {}
    alphas = {}
    missing = {frame: len(regions) for frame in frame_list}
    results = {}
    done = 0
    for future, piece in as_completed(futures, with_results=True):
        if "error" in piece:
            client.cancel(futures)
            raise piece["error"]
        frame = piece["frame"]
        x0, y0, x1, y1 = piece["region"]
        if frame not in images:
            images[frame] = numpy.zeros((full_height, full_width, 3), dtype=numpy.float32)
            if info["alpha"]:
                alphas[frame] = numpy.zeros((full_height, full_width), dtype=numpy.float32)
        images[frame][y0:y1, x0:x1] = piece["image"]
        if info["alpha"] and piece["alpha"] is not None:
            alphas[frame][y0:y1, x0:x1] = piece["alpha"]
        future.release()
        missing[frame] -= 1
        done += 1
        if missing[frame] == 0:
            if outputs is not None:
                path = outputs[frame]
                directory = os.path.dirname(path)
                if directory:
                    os.makedirs(directory, exist_ok=True)
                _lucent._write_image_output(path, images.pop(frame), alphas.pop(frame, None), info["output"])
                results[frame] = path
            else:
                results[frame] = images.pop(frame)
        if progress is not None:
            progress(done, len(futures))
    ordered = [results[f] for f in frame_list]
    return ordered[0] if still else ordered


# -- command line ------------------------------------------------------------------------------


def _frames(text):
    match = re.fullmatch(r"(\d+)\.\.(\d+)(?::(\d+))?", text)
    if not match:
        raise argparse.ArgumentTypeError(
            "expected FIRST..LAST or FIRST..LAST:STEP (frame numbers, LAST included)"
        )
    first, last, step = int(match[1]), int(match[2]), int(match[3] or 1)
    if step < 1:
        raise argparse.ArgumentTypeError("the frame step must be at least 1")
    if first > last:
        raise argparse.ArgumentTypeError(f"the first frame ({first}) is after the last ({last})")
    return range(first, last + 1, step)


def _tiles(text):
    match = re.fullmatch(r"(\d+)(?:x(\d+))?", text)
    if not match:
        raise argparse.ArgumentTypeError("expected N (tiles) or CxR (columns x rows)")
    return int(match[1]) if match[2] is None else (int(match[1]), int(match[2]))


def main(argv=None):
    """`lucent-farm` / `python -m lucent.farm`: renders a scene file on a Dask cluster."""
    parser = argparse.ArgumentParser(
        prog="lucent-farm",
        description="Render a lucent scene in tiles and frames on a Dask cluster; the image is "
        "bit-identical to `lucent render`.",
    )
    parser.add_argument("scene", help="scene file (.yaml, .yml, .json, .nff), visible to every worker at the same path")
    parser.add_argument("-o", "--output", required=True, help="image file (.png, .ppm, .exr); with --frames a pattern such as frame_####.png")
    where = parser.add_mutually_exclusive_group()
    where.add_argument("--scheduler", metavar="ADDRESS", help="address of a running Dask scheduler (tcp://host:8786)")
    where.add_argument("--workers", type=int, metavar="N", help="start a local cluster of N single-threaded workers (default: one per core)")
    parser.add_argument("--tiles", type=_tiles, default=None, metavar="N|CxR", help="pieces per image (default: one per worker slot for a still, 1 for frames)")
    when = parser.add_mutually_exclusive_group()
    when.add_argument("--frames", type=_frames, metavar="A..B[:STEP]", help="frames of an animation, B included")
    when.add_argument("--frame", type=int, metavar="N", help="one frame of an animation")
    parser.add_argument("--width", type=int)
    parser.add_argument("--height", type=int)
    parser.add_argument("--spp", type=int, help="samples per pixel")
    parser.add_argument("--max-depth", type=int)
    parser.add_argument("--integrator", choices=["whitted", "path"])
    parser.add_argument("--clamp", type=float)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--threads", type=int, help="render threads per task")
    parser.add_argument("--retries", type=int, default=3)
    parser.add_argument("-q", "--quiet", action="store_true", help="no progress on stderr")
    args = parser.parse_args(argv)
    if not os.path.isfile(args.scene):
        print(f"lucent-farm: {args.scene}: no such scene file", file=sys.stderr)
        return 2

    try:
        from distributed import Client, LocalCluster
    except ImportError:
        print("lucent-farm: needs dask.distributed: python3 -m pip install 'dask[distributed]'", file=sys.stderr)
        return 2

    frames = args.frames if args.frames is not None else ([args.frame] if args.frame is not None else None)
    started = time.perf_counter()

    def report(done, total):
        if not args.quiet:
            print(f"\r{done}/{total} pieces", end="" if done < total else "\n", file=sys.stderr, flush=True)

    cluster = client = None
    try:
        if args.scheduler:
            client = Client(args.scheduler)
        else:
            try:
                cores = len(os.sched_getaffinity(0))
            except AttributeError:
                cores = os.cpu_count() or 1
            cluster = LocalCluster(
                n_workers=args.workers or cores, threads_per_worker=1, processes=True, dashboard_address=None
            )
            client = Client(cluster)
        slots = sum(w.get("nthreads", 1) for w in client.scheduler_info()["workers"].values())
        tiles = args.tiles if args.tiles is not None else (max(1, slots) if frames is None else 1)
        written = render(
            args.scene,
            client,
            tiles=tiles,
            frames=frames,
            width=args.width,
            height=args.height,
            spp=args.spp,
            max_depth=args.max_depth,
            integrator=args.integrator,
            clamp=args.clamp,
            seed=args.seed,
            threads=args.threads,
            output=args.output,
            retries=args.retries,
            progress=report,
        )
    except _lucent.SceneError as error:
        print(f"lucent-farm: {error}", file=sys.stderr)
        return 2
    except (ValueError, FileNotFoundError, OSError) as error:
        print(f"lucent-farm: {error}", file=sys.stderr)
        return 2
    finally:
        if client is not None:
            client.close()
        if cluster is not None:
            cluster.close()
    paths = written if isinstance(written, list) else [written]
    if not args.quiet:
        print(
            f"wrote {len(paths)} image{'s' if len(paths) != 1 else ''} in {time.perf_counter() - started:.2f} s"
            + (f": {paths[0]}" if len(paths) == 1 else f": {paths[0]} .. {paths[-1]}"),
            file=sys.stderr,
        )
    return 0


if __name__ == "__main__":
    # Run through the importable module so that Dask pickles `lucent.farm._render_piece`, which
    # the workers can import, not `__main__._render_piece`.
    from lucent.farm import main as _main

    sys.exit(_main())
