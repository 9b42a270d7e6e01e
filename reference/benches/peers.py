"""Times OpenCV's and SciPy's correlation on arrays the `peers` bench writes (see peers.rs).

A line protocol on stdin/stdout, so that the bench can interleave its own timings with these in
one run: the first line out is `ready opencv=<version|missing> scipy=<version|missing>
threads=<OpenCV's threads>`; then for each request line `<image.npy> <kernel.npy> <reps>
<out_prefix> <peers>` (`peers` a comma-separated subset of `opencv,scipy`) it answers one line
`<name>=<seconds> ...`, the best of `reps` calls of each, compute only (arrays already in
memory), and saves each peer's output to `<out_prefix>.<name>.npy` for the bench to compare.

- OpenCV: `cv2.filter2D(a, -1, h, borderType=cv2.BORDER_REPLICATE)` (float64 in and out;
  correlation, anchor at the kernel's centre);
- SciPy: `scipy.ndimage.correlate(a, h, mode='nearest')` (replicate, centre origin).

Both equal MATLAB's `imfilter(a, h, 'replicate')` for odd kernels. A missing module is reported
as `missing` and never timed. `pip install opencv-python-headless scipy` provides both.
"""

import sys
import time

import numpy as np

try:
    import cv2
except ImportError:
    cv2 = None
try:
    import scipy
    import scipy.ndimage
except ImportError:
    scipy = None


def best(f, reps):
    out, times = None, []
    for _ in range(reps):
        t = time.perf_counter()
        out = f()
        times.append(time.perf_counter() - t)
    return min(times), out


def main():
    print(
        "ready opencv=%s scipy=%s threads=%s"
        % (
            cv2.__version__ if cv2 else "missing",
            scipy.__version__ if scipy else "missing",
            cv2.getNumThreads() if cv2 else 0,
        ),
        flush=True,
    )
    for line in sys.stdin:
        image, kernel, reps, prefix, peers = line.split()
        a, h, reps = np.load(image), np.load(kernel), int(reps)
        answers = []
        for name in peers.split(","):
            if name == "opencv" and cv2:
                f = lambda: cv2.filter2D(a, -1, h, borderType=cv2.BORDER_REPLICATE)
            elif name == "scipy" and scipy:
                f = lambda: scipy.ndimage.correlate(a, h, mode="nearest")
            else:
                continue
            seconds, out = best(f, reps)
            np.save("%s.%s.npy" % (prefix, name), out)
            answers.append("%s=%.9f" % (name, seconds))
        print(" ".join(answers), flush=True)


if __name__ == "__main__":
    main()
