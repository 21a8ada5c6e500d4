#!/usr/bin/env python3
"""Renders one large image as tiles spread over lightcast replicas, and stitches them.

Each tile is the scene with `image.region` = [x0, y0, x1, y1] (API.md: the window of the full
frame, origin top-left, end exclusive), POSTed to /v1/render concurrently; behind a load balancer
(docker/compose.yaml, a Kubernetes Service) the tiles land on different replicas. A region is
rendered exactly as the same pixels of the full frame, so the stitched PNG's pixels equal a
single full render's. Python 3 standard library only (PNG decoding and encoding with zlib).

    tools/render-tiles.py scene.json -o big.png --server http://localhost:8080 \\
        [--tile 512] [--jobs 8] [--raw big.rgba]

Tiles are PNG (8 or 16 bits, as the scene's output.bit_depth); the output is one PNG of the same
depth and colour type. A tile answered 502/503/504 or not at all is tried again (3 attempts).
"""

import argparse
import concurrent.futures
import json
import struct
import sys
import time
import urllib.error
import urllib.request
import zlib

PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"
CHANNELS = {0: 1, 2: 3, 4: 2, 6: 4}  # PNG colour type -> samples per pixel


class TileError(Exception):
    pass


def decode_png(data):
    """Returns (width, height, colour type, bit depth, rows): rows are the unfiltered scanlines."""
    if data[:8] != PNG_SIGNATURE:
        raise TileError("not a PNG")
    pos, header, idat = 8, None, []
    while pos + 8 <= len(data):
        length, kind = struct.unpack(">I4s", data[pos:pos + 8])
        body = data[pos + 8:pos + 8 + length]
        if len(body) != length:
            raise TileError("truncated PNG chunk")
        if zlib.crc32(kind + body) != struct.unpack(">I", data[pos + 8 + length:pos + 12 + length])[0]:
            raise TileError(f"bad CRC in PNG chunk {kind!r}")
        pos += 12 + length
        if kind == b"IHDR":
            header = struct.unpack(">IIBBBBB", body)
        elif kind == b"IDAT":
            idat.append(body)
        elif kind == b"IEND":
            break
    if header is None:
        raise TileError("PNG without IHDR")
    width, height, depth, colour, _, _, interlace = header
    if colour not in CHANNELS or depth not in (8, 16) or interlace != 0:
        raise TileError(f"unsupported PNG: colour type {colour}, depth {depth}, interlace {interlace}")
    bpp = CHANNELS[colour] * depth // 8  # bytes per pixel, the filters' unit
    stride = width * bpp
    raw = zlib.decompress(b"".join(idat))
    if len(raw) != height * (stride + 1):
        raise TileError("PNG image data has the wrong size")
    rows, previous = [], bytearray(stride)
    for y in range(height):
        start = y * (stride + 1)
        kind, line = raw[start], bytearray(raw[start + 1:start + 1 + stride])
        unfilter(kind, line, previous, bpp)
        rows.append(bytes(line))
        previous = line
    return width, height, colour, depth, rows


def unfilter(kind, line, previous, bpp):
    """Undoes one PNG scanline filter (RFC 2083, section 6) in place."""
    n = len(line)
    if kind == 0:
        return
    if kind == 1:
        for i in range(bpp, n):
            line[i] = (line[i] + line[i - bpp]) & 0xFF
    elif kind == 2:
        for i in range(n):
            line[i] = (line[i] + previous[i]) & 0xFF
    elif kind == 3:
        for i in range(n):
            left = line[i - bpp] if i >= bpp else 0
            line[i] = (line[i] + ((left + previous[i]) >> 1)) & 0xFF
    elif kind == 4:
        for i in range(n):
            a = line[i - bpp] if i >= bpp else 0
            b = previous[i]
            c = previous[i - bpp] if i >= bpp else 0
            p = a + b - c
            pa, pb, pc = abs(p - a), abs(p - b), abs(p - c)
            predictor = a if pa <= pb and pa <= pc else (b if pb <= pc else c)
            line[i] = (line[i] + predictor) & 0xFF
    else:
        raise TileError(f"unknown PNG filter type {kind}")


def encode_png(width, height, colour, depth, rows):
    def chunk(kind, body):
        return struct.pack(">I", len(body)) + kind + body + struct.pack(">I", zlib.crc32(kind + body))
    # Filter 0 (none) on every row: simple, and stitching must not depend on a filter choice.
    raw = b"".join(b"\x00" + row for row in rows)
    return (PNG_SIGNATURE + chunk(b"IHDR", struct.pack(">IIBBBBB", width, height, depth, colour, 0, 0, 0))
            + chunk(b"IDAT", zlib.compress(raw, 6)) + chunk(b"IEND", b""))


def tile_regions(width, height, tile):
    """[x0, y0, x1, y1] for every tile, row by row; the last row and column may be smaller."""
    return [[x, y, min(x + tile, width), min(y + tile, height)]
            for y in range(0, height, tile) for x in range(0, width, tile)]


def post_render(server, scene, timeout, attempts=3):
    body = json.dumps(scene).encode()
    url = server.rstrip("/") + "/v1/render"
    for attempt in range(1, attempts + 1):
        request = urllib.request.Request(url, data=body, headers={"Content-Type": "application/json"})
        try:
            with urllib.request.urlopen(request, timeout=timeout) as answer:
                return answer.read()
        except urllib.error.HTTPError as e:
            detail = e.read()[:500].decode(errors="replace")
            if e.code not in (502, 503, 504) or attempt == attempts:
                raise TileError(f"HTTP {e.code}: {detail}") from None
        except (urllib.error.URLError, ConnectionError, TimeoutError) as e:
            if attempt == attempts:
                raise TileError(f"{url}: {e}") from None
        time.sleep(0.2 * attempt)
    raise AssertionError("unreachable")


def render_tiled(scene, server, tile=512, jobs=8, timeout=120):
    """Returns (width, height, colour, depth, rows) of the full frame, rendered tile by tile."""
    image = dict(scene.get("image") or {})
    if image.get("region") is not None:
        raise TileError("the scene already has image.region; tiles are regions of the full frame")
    width, height = int(image.get("width", 640)), int(image.get("height", 480))
    output = dict(scene.get("output") or {})
    if output.get("format", "png") != "png":
        raise TileError("tiles are stitched as PNG: set output.format to png (or leave it out)")

    def one(region):
        tile_scene = dict(scene, image=dict(image, region=region), output=dict(output, format="png"))
        w, h, colour, depth, rows = decode_png(post_render(server, tile_scene, timeout))
        if (w, h) != (region[2] - region[0], region[3] - region[1]):
            raise TileError(f"tile {region}: the server answered {w}x{h}")
        return region, colour, depth, rows

    regions = tile_regions(width, height, tile)
    with concurrent.futures.ThreadPoolExecutor(max_workers=jobs) as pool:
        tiles = list(pool.map(one, regions))
    kinds = {(colour, depth) for _, colour, depth, _ in tiles}
    if len(kinds) != 1:
        raise TileError(f"tiles differ in PNG colour type/depth: {sorted(kinds)}")
    colour, depth = kinds.pop()
    bpp = CHANNELS[colour] * depth // 8
    rows = [bytearray(width * bpp) for _ in range(height)]
    for (x0, y0, x1, y1), _, _, tile_rows in tiles:
        for dy, line in enumerate(tile_rows):
            rows[y0 + dy][x0 * bpp:x1 * bpp] = line
    return width, height, colour, depth, [bytes(r) for r in rows]


def main(argv):
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("scene", help="scene JSON file ('-' for stdin)")
    parser.add_argument("-o", "--output", required=True, help="the stitched PNG")
    parser.add_argument("--server", default="http://localhost:8080", help="lightcast or its load balancer")
    parser.add_argument("--tile", type=int, default=512, help="tile size in pixels (square)")
    parser.add_argument("--jobs", type=int, default=8, help="tiles in flight at once")
    parser.add_argument("--timeout", type=float, default=120, help="seconds per tile request")
    parser.add_argument("--raw", help="also write the pixels, rows top to bottom, no header")
    args = parser.parse_args(argv)
    if args.tile < 1 or args.jobs < 1:
        parser.error("--tile and --jobs must be at least 1")
    with (sys.stdin if args.scene == "-" else open(args.scene)) as f:
        scene = json.load(f)
    started = time.monotonic()
    try:
        width, height, colour, depth, rows = render_tiled(scene, args.server, args.tile, args.jobs, args.timeout)
    except TileError as e:
        print(f"render-tiles: {e}", file=sys.stderr)
        return 1
    with open(args.output, "wb") as f:
        f.write(encode_png(width, height, colour, depth, rows))
    if args.raw:
        with open(args.raw, "wb") as f:
            f.write(b"".join(rows))
    count = len(tile_regions(width, height, args.tile))
    print(f"render-tiles: {width}x{height} from {count} tiles in {time.monotonic() - started:.2f} s -> {args.output}",
          file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
