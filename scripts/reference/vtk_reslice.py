#!/usr/bin/python3
"""The reference resampler: VTK's vtkImageReslice (python3-vtk9).

Reads a raw volume (uint8, t-major, then y, then x, channels interleaved),
samples it on one plane with the stfx contract (output pixel (i, j) samples
origin + (i + 0.5) u + (j + 0.5) v; ResliceAxes columns u, v, n and
origin + u/2 + v/2; unit output spacing; Border on; background 0) and writes
the output image as raw bytes. With --time, repeats the reslice and prints the
median time per output frame in milliseconds.
"""
import argparse
import statistics
import sys
import time

import numpy as np
import vtk
from vtk.util import numpy_support


def plane_arg(text):
    groups = [list(map(float, g.split(","))) for g in text.split(";")]
    if len(groups) != 3 or any(len(g) != 3 for g in groups):
        raise argparse.ArgumentTypeError("expected 'ox,oy,ot;ux,uy,ut;vx,vy,vt'")
    return [np.array(g) for g in groups]


def make_image(volume):
    n, h, w, c = volume.shape
    image = vtk.vtkImageData()
    image.SetDimensions(w, h, n)
    image.SetSpacing(1, 1, 1)
    image.SetOrigin(0, 0, 0)
    scalars = numpy_support.numpy_to_vtk(volume.reshape(-1, c), deep=0, array_type=vtk.VTK_UNSIGNED_CHAR)
    image.GetPointData().SetScalars(scalars)
    return image, scalars


def make_reslice(image, plane, size, interp, threads):
    origin, u, v = plane
    normal = np.cross(u, v)
    normal = normal / np.linalg.norm(normal)
    start = origin + 0.5 * u + 0.5 * v
    axes = vtk.vtkMatrix4x4()
    for row in range(3):
        axes.SetElement(row, 0, u[row])
        axes.SetElement(row, 1, v[row])
        axes.SetElement(row, 2, normal[row])
        axes.SetElement(row, 3, start[row])
    reslice = vtk.vtkImageReslice()
    reslice.SetInputData(image)
    reslice.SetResliceAxes(axes)
    reslice.SetOutputSpacing(1, 1, 1)
    reslice.SetOutputOrigin(0, 0, 0)
    reslice.SetOutputExtent(0, size[0] - 1, 0, size[1] - 1, 0, 0)
    reslice.SetOutputDimensionality(2)
    reslice.BorderOn()
    reslice.SetBackgroundLevel(0)
    {"nearest": reslice.SetInterpolationModeToNearestNeighbor,
     "linear": reslice.SetInterpolationModeToLinear,
     "cubic": reslice.SetInterpolationModeToCubic}[interp]()
    if threads:
        reslice.SetNumberOfThreads(threads)
    return reslice


def main():
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--input", help="raw volume file (omit with --synthetic)")
    parser.add_argument("--dims", nargs=4, type=int, metavar=("W", "H", "N", "C"), required=True)
    parser.add_argument("--synthetic", action="store_true", help="make a smooth synthetic volume instead of --input")
    parser.add_argument("--plane", type=plane_arg, required=True)
    parser.add_argument("--size", required=True, help="output WxH")
    parser.add_argument("--interp", choices=["nearest", "linear", "cubic"], default="linear")
    parser.add_argument("--threads", type=int, default=0)
    parser.add_argument("--output", help="raw output image file")
    parser.add_argument("--time", type=int, default=0, metavar="REPEATS")
    args = parser.parse_args()

    w, h, n, c = args.dims
    if args.synthetic:
        volume = synthetic_volume(w, h, n, c)
    else:
        volume = np.fromfile(args.input, dtype=np.uint8)
        if volume.size != w * h * n * c:
            sys.exit(f"{args.input}: {volume.size} bytes, expected {w * h * n * c}")
        volume = volume.reshape(n, h, w, c)
    size = tuple(int(s) for s in args.size.split("x"))
    image, keep_alive = make_image(volume)
    reslice = make_reslice(image, args.plane, size, args.interp, args.threads)
    run_and_write(reslice, args.time, args.output)
    del keep_alive


def run_and_write(reslice, repeats, output):
    """Updates the reslice; with `repeats`, prints its median time; with
    `output`, writes its image's bytes."""
    reslice.Update()
    if repeats:
        print(f"vtk_ms {median_update_ms(reslice, repeats):.3f}")
    if output:
        out = numpy_support.vtk_to_numpy(reslice.GetOutput().GetPointData().GetScalars())
        out.astype(np.uint8).tofile(output)


def median_update_ms(algorithm, repeats):
    """The median time of `repeats` forced updates of a VTK algorithm, in ms."""
    times = []
    for _ in range(repeats):
        algorithm.Modified()
        start = time.perf_counter()
        algorithm.Update()
        times.append((time.perf_counter() - start) * 1000.0)
    return statistics.median(times)


def synthetic_volume(w, h, n, c):
    """Smooth gradients plus a moving pattern: the same formula as bench/volume.h."""
    t = np.arange(n, dtype=np.uint32).reshape(n, 1, 1, 1)
    y = np.arange(h, dtype=np.uint32).reshape(1, h, 1, 1)
    x = np.arange(w, dtype=np.uint32).reshape(1, 1, w, 1)
    ch = np.arange(c, dtype=np.uint32).reshape(1, 1, 1, c)
    return ((x * 3 + y * 5 + t * 7 + ch * 85 + ((x ^ y) & 31)) & 255).astype(np.uint8)


if __name__ == "__main__":
    main()
