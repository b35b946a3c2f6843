# Run by check_yade_peer.py inside YADE: a small periodic Hertz-Mindlin packing (250 spheres, mu = 0.4)
# compressed to 100 kPa, written with granstiff's exporter, plus YADE's own stress and torques.
# Usage: yade -n -x yade_packing.py EXPORTER OUT.h5
import math
import sys

import numpy as np
from yade import pack

exporter, out = sys.argv[-2], sys.argv[-1]
O.periodic = True
mat = O.materials.append(FrictMat(young=69.6e9, poisson=0.2, density=2500, frictionAngle=math.atan(0.4)))
sp = pack.SpherePack()
sp.makeCloud((0, 0, 0), (1.6e-3, 1.6e-3, 1.6e-3), rMean=1e-4, rRelFuzz=0.1, periodic=True, num=250, seed=1)
sp.toSimulation(material=mat)
O.engines = [ForceResetter(), InsertionSortCollider([Bo1_Sphere_Aabb()]),
             InteractionLoop([Ig2_Sphere_Sphere_ScGeom()], [Ip2_FrictMat_FrictMat_MindlinPhys()],
                             [Law2_ScGeom_MindlinPhys_Mindlin()]),
             PeriTriaxController(goal=(-1e5, -1e5, -1e5), stressMask=7, maxUnbalanced=1e-2, relStressTol=1e-3,
                                 doneHook="O.pause()", dynCell=True, maxStrainRate=(1000, 1000, 1000)),
             NewtonIntegrator(damping=0.3)]
O.dt = 0.3 * PWaveTimeStep()
O.run(200000, True)
# YADE's last step moved the spheres after its forces: evaluate the forces once more at the positions
# written (reset, collide, the contact law; no motion), as granstiff's import does.
for engine in O.engines[:3]:
    engine()
exec(open(exporter).read())
write_granstiff_arrays(out)
spheres = [b for b in O.bodies if b is not None]
np.savez(out + ".yade.npz", torque=np.array([tuple(O.forces.t(b.id)) for b in spheres]),
         stress=np.array(getStress()), iterations=O.iter)
