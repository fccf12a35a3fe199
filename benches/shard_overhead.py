#!/usr/bin/env python3
# Sharding overhead: total CPU time (user + sys, one thread each) of N = 1, 2,
# 4, 8 shards of one map run one after another, plus their merge, against the
# unsharded run; medians of REPS (default 5: the machine is shared and noisy). Run from the repository after
# `cargo build --release`: python3 benches/shard_overhead.py
import os, resource, subprocess, shutil, statistics
G='target/release/gearchaos'; S='studies/seed-map.toml'
AX=['--x','omega:0.1:1.637:40','--y','backlash:0.01:0.2:16']
env=dict(os.environ, RAYON_NUM_THREADS='1')
REPS=int(os.environ.get('REPS', '5'))
def cpu(cmds):
    r0=resource.getrusage(resource.RUSAGE_CHILDREN)
    for c in cmds: subprocess.run(c, env=env, check=True, stdout=subprocess.DEVNULL)
    r1=resource.getrusage(resource.RUSAGE_CHILDREN)
    return (r1.ru_utime-r0.ru_utime)+(r1.ru_stime-r0.ru_stime)
res={k:[] for k in ['u',1,2,4,8]}
for rep in range(REPS):
    shutil.rmtree('/tmp/bs', ignore_errors=True); os.makedirs('/tmp/bs')
    res['u'].append(cpu([[G,'map',S,*AX,'--quiet','--out','/tmp/bs/single']]))
    for n in [1,2,4,8]:
        cmds=[[G,'map',S,*AX,'--quiet','--shard',f'{k}/{n}','--out',f'/tmp/bs/s{n}'] for k in range(1,n+1)]
        cmds.append([G,'merge',S,f'/tmp/bs/s{n}','--quiet','--out',f'/tmp/bs/m{n}'])
        res[n].append(cpu(cmds))
u=statistics.median(res['u'])
print(f"unsharded median CPU {u:.3f} s ({res['u']})")
for n in [1,2,4,8]:
    m=statistics.median(res[n]); print(f"N={n}: median CPU {m:.3f} s, ratio {m/u:.3f} ({[round(x,3) for x in res[n]]})")

# Balance: each shard's CPU time against its expected share of the cost (the
# cost model the units were balanced by, `expected_share` in the shard file),
# for the map above with the speed along x and along y (the low speeds take
# the most steps per mesh period), continued (a unit is a row: 16 or 40
# units) and fresh (a unit is a cell: 640). Medians of REPS per shard; max/mean
# of the measured per-shard times.
import json
AY=['--x','backlash:0.01:0.2:16','--y','omega:0.1:1.637:40']
for start in ['continue', 'fresh']:
  for name, ax in [('omega along x', AX), ('omega along y', AY)]:
    for n in [4, 8]:
        times = {k: [] for k in range(1, n+1)}
        for rep in range(REPS):
            shutil.rmtree('/tmp/bs', ignore_errors=True); os.makedirs('/tmp/bs')
            for k in range(1, n+1):
                times[k].append(cpu([[G,'map',S,*ax,'--start',start,'--quiet','--shard',f'{k}/{n}','--out','/tmp/bs/b']]))
        med = [statistics.median(times[k]) for k in range(1, n+1)]
        f = [json.load(open(f'/tmp/bs/b/shard-{k}-of-{n}.json')) for k in range(1, n+1)]
        share = [x['expected_share'] for x in f]
        mean = sum(med)/n
        print(f"{start}, {name}, N={n} ({f[0]['rows']} units): per-shard CPU {[round(t,2) for t in med]} s, "
              f"max/mean {max(med)/mean:.3f}; expected max/mean {max(share)*n:.3f}; "
              f"measured vs expected share {[round(t/sum(med)/e,2) for t, e in zip(med, share)]}")
