"""Open3D segment_plane + mean on the crops bench_grasp wrote: the paper's rule (plane fit on the
box's points, the mean of the rest) done by Open3D, beside the same rule in C++ (PCL RANSAC) on
the same crops, and the error to the true centre.

Open3D runs with probability=0.99, the adaptive stop PCL's RANSAC uses (grasp/include/imdial/
grasp/og.h, TableFit::max_iterations), and the same distance threshold (0.01 m) and iteration cap
(1000); Open3D 0.16's default, 0.99999999, runs all 1000 iterations and is timed too, as users
get it. Each crop is timed three times and the median kept, as bench_grasp does.

usage: open3d_compare.py CROPS_DIR
Prints O3D_MS (median over crops, probability 0.99) and O3D_THREADS (CPU time / wall time).
"""
import sys, time
import numpy as np
import open3d as o3d

d = sys.argv[1]
rows = [l.split() for l in open(f"{d}/index.txt")]
times = {0.99: [], 0.99999999: []}
cpu = wall = 0.0
errs, ours_t, ours_e, paper_e, paper_t = [], [], [], [], []
for name, cx, cy, cz, t_ours, e_ours, e_paper, t_paper in rows:
    xyz = np.fromfile(f"{d}/{name}", dtype=np.float32).reshape(-1, 3).astype(np.float64)
    pc = o3d.geometry.PointCloud(o3d.utility.Vector3dVector(xyz))
    for p in times:
        t = []
        for _ in range(3):
            t0, c0 = time.perf_counter(), time.process_time()
            _, inl = pc.segment_plane(distance_threshold=0.01, ransac_n=3, num_iterations=1000, probability=p)
            mask = np.ones(len(xyz), bool); mask[inl] = False
            c = xyz[mask].mean(axis=0)
            t.append((time.perf_counter() - t0) * 1000)
            if p == 0.99:
                wall += time.perf_counter() - t0
                cpu += time.process_time() - c0
        times[p].append(float(np.median(t)))
        if p == 0.99:
            errs.append(np.linalg.norm(c - np.array([float(cx), float(cy), float(cz)])) * 1000)
    ours_t.append(float(t_ours)); ours_e.append(float(e_ours)); paper_e.append(float(e_paper)); paper_t.append(float(t_paper))
print(f"{len(rows)} crops (100x100 px): Open3D {o3d.__version__} segment_plane(0.01, 3, 1000, probability=0.99) + mean: "
      f"median {np.median(times[0.99]):.2f} ms, centroid error mean {np.mean(errs):.1f} mm (median {np.median(errs):.1f}); "
      f"at Open3D's default probability 0.99999999: median {np.median(times[0.99999999]):.2f} ms")
print(f"paper rule in C++ (PCL RANSAC + mean) on the same crops: median {np.median(paper_t):.2f} ms, error mean {np.mean(paper_e):.1f} mm")
print(f"ours (full OG incl. per-frame table fit): median {np.median(ours_t):.2f} ms, grasp_point error mean "
      f"{np.mean(ours_e):.1f} mm (median {np.median(ours_e):.1f})")
print(f"O3D_MS {np.median(times[0.99]):.3f}")
print(f"O3D_DEFAULT_MS {np.median(times[0.99999999]):.3f}")
print(f"O3D_THREADS {cpu / wall:.2f}")
print(f"PAPER_CC_MS {np.median(paper_t):.3f}")
