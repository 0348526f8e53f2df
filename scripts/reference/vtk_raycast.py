#!/usr/bin/python3
"""The reference volume view: VTK's vtkFixedPointVolumeRayCastMapper (python3-vtk9).

Builds the synthetic volume of bench/view_bench.cpp (identical bytes):
  r2 = (2x-255)^2 + (2y-255)^2 + (2t-255)^2
  value = r2 < 240^2 ? 64 + (r2 // 256 + x + 2y + 3t) % 192 : 0
renders a SIZE view with the bench's camera (azimuth 30, elevation 20 in the
stfx senses, orthographic, the x-y extent filling the view), sample distance
1 voxel, no automatic sample-distance adjustment, offscreen, and prints
"MODE MS" (the median milliseconds per frame of --time renders).
The transfer function is stfx's default: opacity 0 up to 16, rising linearly
to 0.08 at 255; grey colour ramp.
"""
import argparse
import math
import statistics
import sys
import time

import numpy as np
import vtk
from vtk.util import numpy_support


def synthetic(side):
    t, y, x = np.meshgrid(np.arange(side), np.arange(side), np.arange(side), indexing="ij")
    r2 = (2 * x - 255) ** 2 + (2 * y - 255) ** 2 + (2 * t - 255) ** 2
    return np.where(r2 < 240 * 240, 64 + (r2 // 256 + x + 2 * y + 3 * t) % 192, 0).astype(np.uint8)


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--side", type=int, default=256)
    parser.add_argument("--size", default="512x512")
    parser.add_argument("--mode", choices=["composite", "mip"], default="composite")
    parser.add_argument("--threads", type=int, default=2)
    parser.add_argument("--time", type=int, default=7, help="renders to time (after one warm-up)")
    args = parser.parse_args()
    width, height = (int(v) for v in args.size.split("x"))

    volume = synthetic(args.side)  # (t, y, x): VTK's x fastest, as stfx frames
    image = vtk.vtkImageData()
    image.SetDimensions(args.side, args.side, args.side)
    image.SetSpacing(1, 1, 1)
    image.SetOrigin(0, 0, 0)
    scalars = numpy_support.numpy_to_vtk(volume.reshape(-1), deep=1, array_type=vtk.VTK_UNSIGNED_CHAR)
    image.GetPointData().SetScalars(scalars)

    vtk.vtkMultiThreader.SetGlobalMaximumNumberOfThreads(args.threads)
    mapper = vtk.vtkFixedPointVolumeRayCastMapper()
    mapper.SetInputData(image)
    mapper.SetNumberOfThreads(args.threads)
    mapper.AutoAdjustSampleDistancesOff()
    mapper.SetSampleDistance(1.0)
    mapper.SetImageSampleDistance(1.0)
    mapper.SetBlendModeToMaximumIntensity() if args.mode == "mip" else mapper.SetBlendModeToComposite()

    opacity = vtk.vtkPiecewiseFunction()
    opacity.AddPoint(0, 0.0)
    opacity.AddPoint(16, 0.0)
    opacity.AddPoint(255, 0.08 if args.mode == "composite" else 1.0)
    colour = vtk.vtkColorTransferFunction()
    colour.AddRGBPoint(0, 0, 0, 0)
    colour.AddRGBPoint(255, 1, 1, 1)
    prop = vtk.vtkVolumeProperty()
    prop.SetScalarOpacity(opacity)
    prop.SetColor(colour)
    prop.SetScalarOpacityUnitDistance(1.0)
    prop.SetInterpolationTypeToLinear()
    prop.ShadeOff()
    actor = vtk.vtkVolume()
    actor.SetMapper(mapper)
    actor.SetProperty(prop)

    renderer = vtk.vtkRenderer()
    renderer.AddVolume(actor)
    renderer.SetBackground(0, 0, 0)
    window = vtk.vtkRenderWindow()
    window.SetOffScreenRendering(1)
    window.SetMultiSamples(0)
    window.AddRenderer(renderer)
    window.SetSize(width, height)

    # stfx's camera: forward = Ry(az) Rx(el) (0,0,1), down = Ry Rx (0,1,0);
    # VTK's view-up is -down (y grows downwards in stfx frames).
    az, el = math.radians(30), math.radians(20)
    forward = np.array([math.sin(az) * math.cos(el), math.sin(el), math.cos(az) * math.cos(el)])
    down = np.array([-math.sin(az) * math.sin(el), math.cos(el), -math.cos(az) * math.sin(el)])
    centre = np.full(3, (args.side - 1) / 2)
    camera = renderer.GetActiveCamera()
    camera.ParallelProjectionOn()
    camera.SetFocalPoint(*centre)
    camera.SetPosition(*(centre - 2 * args.side * math.sqrt(3) * forward))
    camera.SetViewUp(*(-down))
    spacing = max(args.side / width, args.side / height)
    camera.SetParallelScale(0.5 * height * spacing)  # half the view height in voxels
    renderer.ResetCameraClippingRange()

    window.Render()  # warm-up (builds the mapper's min/max volume)
    times = []
    for k in range(args.time):
        camera.Azimuth(1e-4 if k % 2 == 0 else -1e-4)  # forces a new ray cast
        start = time.perf_counter()
        window.Render()
        times.append((time.perf_counter() - start) * 1000)
    print(f"{args.mode} {statistics.median(times):.2f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
