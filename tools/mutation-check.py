#!/usr/bin/env python3
"""Mutation check of the shading code: does the test suite catch small, plausible bugs?

Applies each mutation of MUTATIONS below, one at a time, to a file of core/ (the lighting, render
and Phong code), rebuilds the test binaries in a build tree of its own (build/mutation, Release),
runs the OSMesa conformance tests and then the unit tests until the first failure, and puts the
file back. A mutation is caught when a test fails; one that passes every test survived, and the
check fails. Each mutation must match its file exactly once, so that a change to the code that
moves it away is noticed rather than silently skipped.

  tools/mutation-check.py                 every mutation
  tools/mutation-check.py --only 3 7      some of them (numbers from --list)
  tools/mutation-check.py --list          the list

Run on demand (about a minute per mutation on two cores): not part of .ci/run.
"""
import argparse
import os
import re
import subprocess
import sys
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))

# (file, text, replacement, what the bug is). Grouped by the kind of bug.
MUTATIONS = [
    # Phong, separate specular
    ("core/render_phong.cpp",
     "o[j] = clamp01(clamp01(base[c] + a[c] * A[j] + d[c] * D[j]) + clamp01(s[c] * S[j]));",
     "o[j] = clamp01(clamp01(base[c] + a[c] * A[j] + d[c] * D[j]));",
     "Phong with separate specular drops the specular part"),
    ("core/render_phong.cpp",
     "o[j] = clamp01(base[c] + a[c] * A[j] + d[c] * D[j] + s[c] * S[j]);",
     "o[j] = clamp01(base[c] + a[c] * A[j] + d[c] * D[j]);",
     "Phong with a single colour drops the specular part"),
    # Phong, two-sided lighting
    ("core/render_phong.cpp",
     "const Material& material = back ? ro.object->back_material : ro.object->material;",
     "const Material& material = ro.object->material;",
     "Phong two-sided lighting takes the front material on back faces"),
    ("core/render_phong.cpp",
     "back ? -1.0f : 1.0f,",
     "1.0f,",
     "Phong two-sided lighting does not negate the normal on back faces"),
    ("core/render.cpp",
     "const bool back = scene_.lighting.two_side && !ro.is_front(hit.triangle);",
     "const bool back = scene_.lighting.two_side && ro.is_front(hit.triangle);",
     "two-sided lighting picks the side the wrong way round"),
    # Phong, normals
    ("core/render_phong.cpp",
     "nx[j] = unit ? x / len : 0.0f;",
     "nx[j] = unit ? x : 0.0f;",
     "Phong does not renormalize the interpolated normal (x)"),
    # Phong, color_material
    ("core/render_phong.cpp",
     "  if (ro.object->color_material != ColorMaterial::none) {\n    // The material differs per sample",
     "  if (false) {\n    // The material differs per sample",
     "Phong ignores color_material"),
    ("core/render.cpp",
     "lerp3(color_at(mc, v[0]), color_at(mc, v[1]), color_at(mc, v[2]), bary)",
     "lerp3(color_at(mc, v[0]), color_at(mc, v[1]), color_at(mc, v[2]), hit.weights)",
     "Phong's vertex colour ignores screen interpolation"),
    # Phong, the several-objects (gather) path
    ("core/render_phong.cpp",
     "gw0[j] = w0_[s], gw1[j] = w1_[s], gw2[j] = w2_[s];",
     "gw0[j] = w0_[s], gw1[j] = w2_[s], gw2[j] = w1_[s];",
     "Phong swaps two barycentric weights on the several-objects path"),
    ("core/render_phong.cpp",
     "if (color_material) gcolors[j] = vertex_color_[s];",
     "if (color_material) gcolors[j] = vertex_color_[from + j];",
     "Phong's vertex colours out of order on the several-objects path"),
    # Screen-space interpolation
    ("core/render.cpp",
     "wy = scene_.image.height - image_y - 1 + (1.0f - off.y);",
     "wy = scene_.image.height - image_y + (1.0f - off.y);",
     "screen-space interpolation one row off"),
    ("core/render.cpp",
     "const float wx = image_x + off.x,",
     "const float wx = image_x + 0.5f,",
     "screen-space interpolation ignores the sample's x offset"),
    ("core/render.cpp",
     "return glm::vec3(1.0f - l1 - l2, l1, l2);",
     "return glm::vec3(1.0f - l1 - l2, l2, l1);",
     "screen-space barycentrics swapped"),
    ("core/render.cpp",
     "lerp3(vec3_at(sec, v[0]), vec3_at(sec, v[1]), vec3_at(sec, v[2]), bary)",
     "lerp3(vec3_at(sec, v[0]), vec3_at(sec, v[1]), vec3_at(sec, v[2]), hit.weights)",
     "Gouraud's secondary colour ignores screen interpolation"),
    # Flat shading
    ("core/render.cpp",
     "(color_at(colors, v[0]) + color_at(colors, v[1]) + color_at(colors, v[2])) / 3.0f;",
     "(color_at(colors, v[0]) + color_at(colors, v[1]) + color_at(colors, v[1])) / 3.0f;",
     "flat average counts one vertex twice"),
    ("core/render.cpp",
     "buf.colors[slot] = color_at(colors, v[2]);  // GL's provoking vertex: the last",
     "buf.colors[slot] = color_at(colors, v[0]);  // GL's provoking vertex: the last",
     "flat provoking takes the first vertex"),
    # Supersampling
    ("core/sample_pattern.h",
     "out.emplace_back((c + 0.5f) / in_row, (r + 0.5f) / rows);",
     "out.emplace_back((c + 0.5f) / in_row, (r + 0.25f) / rows);",
     "supersampling rows a quarter cell off"),
    ("core/render.cpp",
     "premultiplied += glm::vec3(c) * c.a;",
     "premultiplied += glm::vec3(c);",
     "supersampling resolve does not weight colours by alpha"),
    ("core/render.cpp",
     "out[0] = rgb.r, out[1] = rgb.g, out[2] = rgb.b, out[3] = alpha * inv;",
     "out[0] = rgb.r, out[1] = rgb.g, out[2] = rgb.b, out[3] = std::min(alpha, 1.0f);",
     "supersampling resolve: alpha is not the mean"),
    # The lecture model
    ("core/lighting_kernel.inc",
     "const vf ka = kLecture ? simd::splat(1.0f) : k;",
     "const vf ka = k;",
     "lecture model attenuates the light's ambient"),
    ("core/lighting_kernel.inc",
     "const vf two = 2.0f * n_dot_l;",
     "const vf two = n_dot_l;",
     "lecture model's reflection vector wrong"),
    # Gouraud and the equation (caught before this check existed; kept so that stays so)
    ("core/lighting_kernel.inc",
     "spot = simd::select(c >= cos_cutoff, simd::pow01(simd::max0(c), light.spot_exponent),",
     "spot = simd::select(c >= cos_cutoff, simd::max0(c),",
     "spot exponent ignored"),
    ("core/lighting_kernel.inc",
     "const vf denom = kc + kl * d + kq * d2;",
     "const vf denom = kc + kl * d + kq * d;",
     "quadratic attenuation by d, not d^2"),
]

# The test binaries, in the order they run (the conformance tests first: fastest to fail).
TESTS = ["tests/mesa/lightcast_mesa_tests", "tests/lightcast_tests"]


def run(cmd, **kw):
    return subprocess.run(cmd, cwd=ROOT, text=True, capture_output=True, **kw)


def configure(build):
    if os.path.exists(os.path.join(ROOT, build, "build.ninja")):
        return
    r = run(["cmake", "-S", ".", "-B", build, "-G", "Ninja", "-DCMAKE_BUILD_TYPE=Release",
             "-DLIGHTCAST_BUILD_BENCH=OFF"])
    if r.returncode:
        sys.exit("configure failed:\n" + r.stdout + r.stderr)


def build_tests(build):
    return run(["cmake", "--build", build, "--target", "lightcast_tests", "lightcast_mesa_tests"])


def first_failure(build, timeout):
    """The first failing test's name, or None when every test passes."""
    env = dict(os.environ, GALLIUM_DRIVER="llvmpipe")
    for binary in TESTS:
        try:
            r = run([os.path.join(build, binary), "--gtest_fail_fast", "--gtest_brief=1"],
                    env=env, timeout=timeout)
        except subprocess.TimeoutExpired:
            return f"{os.path.basename(binary)}: timed out after {timeout} s"
        if r.returncode:
            m = re.search(r"^\[  FAILED  \] (\S+)", r.stdout, re.M)
            return m.group(1) if m else f"{os.path.basename(binary)} exit {r.returncode}"
    return None


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--build-dir", default="build/mutation")
    ap.add_argument("--only", type=int, nargs="*")
    ap.add_argument("--list", action="store_true")
    ap.add_argument("--timeout", type=int, default=900, help="seconds per test binary")
    args = ap.parse_args()
    if args.list:
        for i, (path, _, _, what) in enumerate(MUTATIONS, 1):
            print(f"{i:2d}  {path:26s} {what}")
        return 0

    chosen = args.only or list(range(1, len(MUTATIONS) + 1))
    # Every mutation must still find its text, exactly once, before anything is built.
    for i in chosen:
        path, text, _, what = MUTATIONS[i - 1]
        count = open(os.path.join(ROOT, path)).read().count(text)
        if count != 1:
            sys.exit(f"mutation {i} ({what}): its text occurs {count} times in {path}")

    configure(args.build_dir)
    print("building the unmutated tests...", flush=True)
    r = build_tests(args.build_dir)
    if r.returncode:
        sys.exit("the unmutated tree does not build:\n" + r.stdout[-4000:])
    failure = first_failure(args.build_dir, args.timeout)
    if failure:
        sys.exit(f"the unmutated tree fails a test: {failure}")

    survived = 0
    print(f"\n| # | file | mutation | caught by | s |\n|---|---|---|---|---|")
    for i in chosen:
        path, text, replacement, what = MUTATIONS[i - 1]
        full = os.path.join(ROOT, path)
        original = open(full).read()
        start = time.monotonic()
        try:
            open(full, "w").write(original.replace(text, replacement, 1))
            r = build_tests(args.build_dir)
            if r.returncode:
                verdict = "does not build (fix the list)"
                survived += 1
            else:
                caught = first_failure(args.build_dir, args.timeout)
                verdict = caught if caught else "**SURVIVED**"
                survived += caught is None
        finally:
            open(full, "w").write(original)
        print(f"| {i} | {path} | {what} | {verdict} | {time.monotonic() - start:.0f} |", flush=True)

    # Leave the build tree matching the sources again.
    build_tests(args.build_dir)
    print(f"\n{len(chosen) - survived} of {len(chosen)} mutations caught")
    return 1 if survived else 0


if __name__ == "__main__":
    sys.exit(main())
