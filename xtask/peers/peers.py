"""The paper's job with a peer library, timed stage by stage, for `cargo xtask bench-peers`.

    python peers.py {opencv,skimage} IMAGE.png REPEATS X CANNY_HIGH
    python peers.py whole COMMAND [ARGS...]

Prints one JSON object: per stage the seconds of each timed run (after one warm-up), the
results (Otsu level, N_x, T*, region count) so the caller can check that the jobs agree, the
library versions and the process's peak resident memory (VmHWM). Loading the image is not
timed. Single thread: the caller sets OMP_NUM_THREADS=1 and we call cv2.setNumThreads(1).
With REPEATS 0 the job runs once, untimed: the whole-process form of the job.

`whole` runs COMMAND once and prints its wall time, from start to exit, and its peak resident
memory (the children's `ru_maxrss`): how the caller times whole processes, ours and the peers'.

The stages, with each library's closest functions (differences from our MATLAB semantics are
stated where they arise):

- otsu: histogram, Otsu level, binary I > T. Both peers take the first maximum of the
  between-class variance; MATLAB (and we) take the mean of all maxima.
- improved: the whole improved-Otsu rule, its Otsu included: 3x3 Gaussian (sigma 0.5) of the
  0/1 binary, Canny (high = CANNY_HIGH relative to the largest gradient, low = 0.4 high),
  8-connected edge components with fewer than X pixels (N_x), gamma 1.415 look-up table, Otsu
  of J over the upper class, binary J > T*. The rule always fires here (as on every image of
  the run), so the whole path is timed.
- algorithm2: remove 8-connected components under X pixels, 3x3 dilation, fill holes
  (4-connected background), 8-connected regions with areas and centroids. Neither peer has
  MATLAB's `bwmorph(...,'bridge')`; ours runs it, so our stage does one more pass.
"""

import json
import resource
import subprocess
import sys
import time

import numpy as np

GAMMA = 1.415


def peak_rss_bytes():
    with open("/proc/self/status") as f:
        for line in f:
            if line.startswith("VmHWM:"):
                return int(line.split()[1]) * 1024
    return None


def otsu_of_histogram(hist):
    """First-maximum Otsu on a 256-bin histogram (both peers' rule), as a grey level."""
    p = hist.astype(np.float64) / max(hist.sum(), 1)
    omega = np.cumsum(p)
    mu = np.cumsum(p * np.arange(256))
    mu_t = mu[-1]
    with np.errstate(divide="ignore", invalid="ignore"):
        sigma = (mu_t * omega - mu) ** 2 / (omega * (1.0 - omega))
    sigma = np.nan_to_num(sigma, nan=-1.0, posinf=-1.0)
    return int(np.argmax(sigma))


GAMMA_LUT = np.round(255.0 * (np.arange(256) / 255.0) ** GAMMA).astype(np.uint8)


def opencv_job(img, x, canny_high):
    import cv2

    def otsu():
        t, b = cv2.threshold(img, 0, 255, cv2.THRESH_BINARY + cv2.THRESH_OTSU)
        return int(t), b

    def improved():
        t, b = otsu()
        # OpenCV's GaussianBlur with an explicit 3x3 kernel and sigma 0.5; replicate borders.
        smooth = cv2.GaussianBlur(b, (3, 3), 0.5, borderType=cv2.BORDER_REPLICATE)
        # cv2.Canny has no sigma (it differentiates the 8-bit image with a 3x3 Sobel, not a
        # 13-tap derivative of Gaussian in floating point) and takes absolute thresholds: scale
        # CANNY_HIGH by the largest L2 Sobel magnitude, which costs two Sobel passes.
        # cv2.Canny does not smooth: blur first with MATLAB's sigma sqrt 2 (in 8 bits).
        smooth = cv2.GaussianBlur(smooth, (0, 0), np.sqrt(2.0), borderType=cv2.BORDER_REPLICATE)
        gx = cv2.Sobel(smooth, cv2.CV_32F, 1, 0, ksize=3)
        gy = cv2.Sobel(smooth, cv2.CV_32F, 0, 1, ksize=3)
        top = float(cv2.magnitude(gx, gy).max())
        high = canny_high * top
        edges = cv2.Canny(smooth, 0.4 * high, high, apertureSize=3, L2gradient=True)
        n, _, stats, _ = cv2.connectedComponentsWithStats(edges, connectivity=8)
        n_x = int((stats[1:, cv2.CC_STAT_AREA] < x).sum())
        j = cv2.LUT(img, GAMMA_LUT)
        hist = cv2.calcHist([j], [0], b, [256], [0, 256]).ravel()
        t_star = otsu_of_histogram(hist)
        return t, n_x, t_star, (j > t_star).astype(np.uint8)

    def algorithm2(binary):
        n, labels, stats, _ = cv2.connectedComponentsWithStats(binary, connectivity=8)
        keep = stats[:, cv2.CC_STAT_AREA] >= x
        keep[0] = False
        opened = keep[labels].astype(np.uint8)
        dilated = cv2.dilate(opened, np.ones((3, 3), np.uint8))
        # Fill holes: flood the background from a one-pixel frame (4-connected), then
        # everything the flood did not reach is object.
        framed = cv2.copyMakeBorder(dilated, 1, 1, 1, 1, cv2.BORDER_CONSTANT, value=0)
        mask = np.zeros((framed.shape[0] + 2, framed.shape[1] + 2), np.uint8)
        cv2.floodFill(framed, mask, (0, 0), 2, flags=4)
        filled = (framed[1:-1, 1:-1] != 2).astype(np.uint8)
        n, _, stats, centroids = cv2.connectedComponentsWithStats(filled, connectivity=8)
        return n - 1

    return otsu, improved, algorithm2, {"opencv": cv2.__version__, "numpy": np.__version__}


def skimage_job(img, x, canny_high):
    import scipy
    import scipy.ndimage as ndi
    import skimage
    from skimage import feature, filters, measure, morphology

    def otsu():
        t = int(filters.threshold_otsu(img))
        return t, img > t

    def improved():
        t, b = otsu()
        # truncate=2 gives skimage's Gaussian a radius of 1 (3x3) at sigma 0.5.
        smooth = filters.gaussian(b.astype(np.float64), sigma=0.5, truncate=2.0, mode="nearest")
        # skimage's Canny smooths with sigma (here sqrt 2, as MATLAB), differentiates with Sobel
        # and takes absolute thresholds: scale by the largest Sobel magnitude of the smoothed
        # image (computed here, an extra pass).
        blurred = filters.gaussian(smooth, sigma=np.sqrt(2.0), mode="nearest")
        top = float(np.hypot(ndi.sobel(blurred, 1), ndi.sobel(blurred, 0)).max())
        high = canny_high * top
        edges = feature.canny(smooth, sigma=np.sqrt(2.0), low_threshold=0.4 * high,
                              high_threshold=high, mode="nearest")
        labels = measure.label(edges, connectivity=2)
        areas = np.bincount(labels.ravel())[1:]
        n_x = int((areas < x).sum())
        j = GAMMA_LUT[img]
        t_star = int(filters.threshold_otsu(j[b]))
        return t, n_x, t_star, j > t_star

    def algorithm2(binary):
        # remove_small_objects is 4-connected by default: ask for 8. Since 0.26 the size is
        # `max_size` (removes sizes <= it); before, `min_size` (removes sizes < it).
        try:
            opened = morphology.remove_small_objects(binary.astype(bool), max_size=x - 1,
                                                     connectivity=2)
        except TypeError:
            opened = morphology.remove_small_objects(binary.astype(bool), min_size=x,
                                                     connectivity=2)
        # skimage.morphology's binary_dilation is deprecated (0.26); scipy's is its basis.
        dilated = ndi.binary_dilation(opened, structure=np.ones((3, 3), bool))
        # skimage has no imfill; scipy's binary_fill_holes floods the 4-connected background.
        filled = ndi.binary_fill_holes(dilated)
        regions = measure.regionprops(measure.label(filled, connectivity=2))
        for r in regions:
            r.area, r.centroid  # force the lazy properties
        return len(regions)

    versions = {"scikit-image": skimage.__version__, "scipy": scipy.__version__,
                "numpy": np.__version__}
    return otsu, improved, algorithm2, versions


def timed(f, repeats):
    f()  # warm-up
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        f()
        times.append(time.perf_counter() - start)
    return times


def whole(command):
    start = time.perf_counter()
    done = subprocess.run(command, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    seconds = time.perf_counter() - start
    if done.returncode != 0:
        sys.exit(f"{command[0]} failed: {done.stderr.decode(errors='replace').strip()}")
    peak_kib = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss
    json.dump({"seconds": seconds, "peak_rss_bytes": peak_kib * 1024}, sys.stdout)


def main():
    if sys.argv[1] == "whole":
        return whole(sys.argv[2:])
    library, path, repeats, x, canny_high = sys.argv[1:6]
    repeats, x, canny_high = int(repeats), int(x), float(canny_high)
    if library == "opencv":
        import cv2

        cv2.setNumThreads(1)
        img = cv2.imread(path, cv2.IMREAD_GRAYSCALE)
        job = opencv_job
    else:
        from skimage import io

        img = io.imread(path)
        job = skimage_job
    if img is None or img.ndim != 2 or img.dtype != np.uint8:
        sys.exit(f"{path}: expected an 8-bit grey image")
    otsu, improved, algorithm2, versions = job(img, x, canny_high)
    t, n_x, t_star, binary = improved()
    regions = algorithm2(binary)
    if repeats == 0:
        return
    out = {
        "versions": versions,
        "results": {"otsu": t, "n_x": n_x, "t_star": t_star, "regions": regions},
        "seconds": {
            "otsu": timed(otsu, repeats),
            "improved": timed(improved, repeats),
            "algorithm2": timed(lambda: algorithm2(binary), repeats),
        },
        "peak_rss_bytes": peak_rss_bytes(),
    }
    json.dump(out, sys.stdout)


if __name__ == "__main__":
    main()
