#!/usr/bin/python3
"""VTK sampling a volume at the points of a surface: vtkImageReslice (linear,
Border on, background 0) whose ResliceTransform is a vtkGridTransform
carrying each output pixel (i, j) to its point (x, y, t): the displacement
grid holds point - (i, j, 0) at the output's own pixel positions, so the
transform gives the points exactly there. Reads the points as float64 x, y,
t per pixel (row-major, what bench/surface_bench --write-points writes).
With --time, prints the median time per frame in milliseconds; with
--output, writes the sampled image's bytes.
"""
import argparse
import numpy as np
import vtk
from vtk.util import numpy_support

from vtk_reslice import make_image, run_and_write, synthetic_volume


def main():
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--dims", nargs=4, type=int, metavar=("W", "H", "N", "C"), required=True)
    parser.add_argument("--points", required=True, help="float64 x, y, t per output pixel")
    parser.add_argument("--size", required=True, help="output WxH")
    parser.add_argument("--threads", type=int, default=0)
    parser.add_argument("--time", type=int, default=0, metavar="REPEATS")
    parser.add_argument("--output", help="raw output image file")
    args = parser.parse_args()

    w, h, n, c = args.dims
    ow, oh = (int(s) for s in args.size.split("x"))
    image, keep_alive = make_image(synthetic_volume(w, h, n, c))
    points = np.fromfile(args.points, dtype=np.float64).reshape(oh, ow, 3)
    grid = np.stack(np.meshgrid(np.arange(ow, dtype=np.float64), np.arange(oh, dtype=np.float64)), axis=-1)
    displacement = points.copy()
    displacement[..., :2] -= grid
    field = vtk.vtkImageData()
    field.SetDimensions(ow, oh, 1)
    field.SetSpacing(1, 1, 1)
    field.SetOrigin(0, 0, 0)
    vectors = numpy_support.numpy_to_vtk(displacement.reshape(-1, 3), deep=1, array_type=vtk.VTK_DOUBLE)
    field.GetPointData().SetScalars(vectors)
    transform = vtk.vtkGridTransform()
    transform.SetDisplacementGridData(field)
    transform.SetInterpolationModeToLinear()

    reslice = vtk.vtkImageReslice()
    reslice.SetInputData(image)
    reslice.SetResliceTransform(transform)
    reslice.SetOutputSpacing(1, 1, 1)
    reslice.SetOutputOrigin(0, 0, 0)
    reslice.SetOutputExtent(0, ow - 1, 0, oh - 1, 0, 0)
    reslice.SetOutputDimensionality(2)
    reslice.BorderOn()
    reslice.SetBackgroundLevel(0)
    reslice.SetInterpolationModeToLinear()
    if args.threads:
        reslice.SetNumberOfThreads(args.threads)
    run_and_write(reslice, args.time, args.output)
    del keep_alive


if __name__ == "__main__":
    main()
