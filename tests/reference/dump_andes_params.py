#!/usr/bin/env python
"""Dump the dynamic-model parameters exactly as ANDES parsed them.

Run with the ANDES virtualenv from the repo root::

    /work/venvs/andes/bin/python tests/reference/dump_andes_params.py [case ...]

Writes ``tests/reference/data/params_<case>.md`` with, for every dynamic model
in the case, one row per device: the value read from the raw/dyr data
(``vin``, i.e. the machine/own base) and, where ANDES rescales the parameter,
the system-base value it actually uses (``v``).  Cases are those of
make_andes_refs.py.
"""

import os
import sys

import andes
import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from make_andes_refs import CASES, OUT, build, machine_id  # noqa: E402

SKIP = {'Bus', 'PQ', 'PV', 'Slack', 'Line', 'Area', 'Shunt', 'Fault', 'BusFreq',
        'Toggle', 'Zone', 'Owner'}
META = {'idx', 'u', 'name', 'syn', 'syn2', 'avr', 'bus', 'gen', 'coi', 'coi2', 'busr',
        'busr2', 'busf', 'busf2', 'owner', 'Vn', 'fn', 'Sn', 'Tn', 'wref0',
        'gammap', 'gammaq', 'kp', 'kw', 'subidx', 'ue'}


def fmt(x):
    if isinstance(x, (float, np.floating)):
        return f'{x:.6g}'
    return str(x)


def dump(case):
    ss = build(case)
    lines = [f'# ANDES {andes.__version__} parameter values for `{case}`', '',
             f'raw: `{CASES[case]["raw"]}`, dyr: `{CASES[case]["dyr"]}` (paths under tests/data).',
             'Each cell is `value read from the files` and, if ANDES rescales it to the',
             f'system base, `-> value used`. Sbase = {ss.config.mva:g} MVA.', '']
    for name, mdl in ss.models.items():
        if mdl.n == 0 or name in SKIP or not mdl.flags.tds:
            continue
        params = [p for p in mdl.num_params if p not in META]
        if name in ('GENCLS', 'GENROU'):
            params = ['Sn'] + [p for p in params if p != 'Sn']
        lines += [f'## {name} ({mdl.n} devices)', '']
        head = ['device', 'link'] + params
        lines.append('| ' + ' | '.join(head) + ' |')
        lines.append('|' + '---|' * len(head))
        for i in range(mdl.n):
            if name in ('GENCLS', 'GENROU'):
                link = f'bus {mdl.bus.v[i]} id {machine_id(mdl.subidx.v[i])}'
            elif 'syn' in mdl.__dict__:
                link = f'syn {mdl.syn.v[i]}'
            elif 'avr' in mdl.__dict__:
                link = f'avr {mdl.avr.v[i]}'
            else:
                link = ''
            row = [str(mdl.idx.v[i]), link]
            for p in params:
                prm = mdl.num_params[p]
                vin = prm.vin[i] if prm.vin is not None else prm.v[i]
                v = prm.v[i]
                cell = fmt(vin)
                if not np.isclose(vin, v, rtol=1e-12, atol=0):
                    cell += f' -> {fmt(v)}'
                row.append(cell)
            lines.append('| ' + ' | '.join(row) + ' |')
        lines.append('')
    path = os.path.join(OUT, f'params_{case}.md')
    with open(path, 'w') as fh:
        fh.write('\n'.join(lines) + '\n')
    print('wrote', path)


if __name__ == '__main__':
    andes.config_logger(stream_level=40)
    for c in (sys.argv[1:] or ['kundur_gencls', 'kundur_full', 'ieee14_full',
                               'npcc_full', 'wecc_full']):
        dump(c)
