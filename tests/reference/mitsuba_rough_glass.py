# Mitsuba 3 cross-check of the rough-glass furnace of crates/gpu/tests/render_materials.rs
# (rough_glass_furnace_matches_a_cpu_random_walk): the same faceted sphere (48 rings x 96
# segments, face normals), GGX alpha 0.3, eta 1.5, constant environment 0.5, camera at +4 Z with
# a 0.6 rad vertical field of view, 32x32 box-filtered pixels, 64 path segments. Mitsuba uses
# separable Smith masking; compare with the test run with "masking": "smith_separable".
# Not a test dependency: run by hand (`pip install mitsuba`), it writes sphere.obj and
# mi_img.txt (per-pixel red channel, row-major) in the current folder and prints the means.
# Usage: python3 tests/reference/mitsuba_rough_glass.py [spp]
import math, sys
import mitsuba as mi
mi.set_variant('scalar_rgb')
rings, segs = 48, 96
def p(i, j):
    th = math.pi * i / rings; ph = 2 * math.pi * j / segs
    return (math.sin(th) * math.cos(ph), math.cos(th), -math.sin(th) * math.sin(ph))
v, f = [], []
for i in range(rings):
    for j in range(segs):
        q = [p(i, j), p(i + 1, j), p(i + 1, j + 1), p(i, j + 1)]
        for t in ([0, 1, 2], [0, 2, 3]):
            a, b, c = (q[k] for k in t)
            # the pole triangles of each quad are degenerate (zero area): skip them
            cr = [(b[1]-a[1])*(c[2]-a[2])-(b[2]-a[2])*(c[1]-a[1]), (b[2]-a[2])*(c[0]-a[0])-(b[0]-a[0])*(c[2]-a[2]), (b[0]-a[0])*(c[1]-a[1])-(b[1]-a[1])*(c[0]-a[0])]
            if sum(x*x for x in cr) < 1e-20: continue
            base = len(v); v += [a, b, c]; f.append((base+1, base+2, base+3))
with open('sphere.obj', 'w') as o:
    for x in v: o.write('v %.9g %.9g %.9g\n' % x)
    for x in f: o.write('f %d %d %d\n' % x)
spp = int(sys.argv[1]) if len(sys.argv) > 1 else 1024
for dist in ['ggx']:
    scene = mi.load_dict({
        'type': 'scene',
        'integrator': {'type': 'path', 'max_depth': 64, 'rr_depth': 1000},
        'sensor': {'type': 'perspective', 'fov': math.degrees(0.6), 'fov_axis': 'y',
                   'to_world': mi.ScalarTransform4f().look_at(origin=[0, 0, 4], target=[0, 0, 0], up=[0, 1, 0]),
                   'sampler': {'type': 'independent', 'sample_count': spp},
                   'film': {'type': 'hdrfilm', 'width': 32, 'height': 32, 'rfilter': {'type': 'box'}, 'pixel_format': 'rgb'}},
        'env': {'type': 'constant', 'radiance': {'type': 'rgb', 'value': [0.5, 0.5, 0.5]}},
        'sphere': {'type': 'obj', 'filename': 'sphere.obj', 'face_normals': True,
                   'bsdf': {'type': 'roughdielectric', 'distribution': dist, 'alpha': 0.3, 'int_ior': 1.5, 'ext_ior': 1.0, 'sample_visible': True}},
    })
    img = mi.render(scene)
    arr = img.array
    n = 32*32
    r = [arr[3*k] for k in range(n)]
    open('mi_img.txt','w').write('\n'.join('%.9g' % x for x in r))
    print(dist, 'mitsuba full-image mean', sum(r)/n)
