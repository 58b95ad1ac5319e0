"""The report of `murk sweep`: OUT/report.html from OUT/sweep.json.

  heatmap.png    for a two-key grid: per summary metric, the median over the
                 seeds at each pair of values (rows the first key, columns
                 the second), the figure written in each cell
  metrics.png    each summary metric's median (bars: IQR) against each key,
                 a line per setting of the other keys
  and a table of every setting, sorted by any column with a click.

usage: sweep_report.py OUT
"""
import html
import json
import os
import sys

import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

import engines
from trials_report import save

PANELS = [("drift_percent", "drift [%]", 2), ("ate_rmse_m", "ATE RMSE [m]", 3),
          ("final_position_error_m", "final error [m]", 3), ("nees_position_mean", "ANEES (position)", 2),
          ("estimator_cpu_fraction", "estimator CPU share", 3)]
BETTER = {"nees_position_mean": "3 is consistent"}  # the others: lower is better


def short_key(key):
    parts = key.split(".")
    return ".".join(parts[-2:]) if len(parts) > 1 else key


def as_number(v):
    try:
        return float(v)
    except ValueError:
        return None


def heatmap(s, out):
    keys = list(s["grid"])
    if len(keys) != 2:
        return None
    rows_v, cols_v = s["grid"][keys[0]], s["grid"][keys[1]]
    fig, axes = plt.subplots(1, 4, figsize=(4.2 * 4, 0.55 * len(rows_v) + 2.6))
    for ax, (metric, title, digits) in zip(axes, PANELS[:4]):
        z = np.full((len(rows_v), len(cols_v)), np.nan)
        for st in s["settings"]:
            i, j = rows_v.index(st["setting"][keys[0]]), cols_v.index(st["setting"][keys[1]])
            if st[metric]["median"] is not None:
                z[i, j] = st[metric]["median"]
        finite = z[np.isfinite(z)]
        im = ax.imshow(z, cmap="viridis_r", aspect="auto",
                       vmin=finite.min() if finite.size else 0, vmax=finite.max() if finite.size else 1)
        for i in range(len(rows_v)):
            for j in range(len(cols_v)):
                text = "-" if not np.isfinite(z[i, j]) else "%.*f" % (digits, z[i, j])
                level = (z[i, j] - finite.min()) / (np.ptp(finite) or 1) if np.isfinite(z[i, j]) else 0
                ax.text(j, i, text, ha="center", va="center", fontsize=9,
                        color="black" if level < 0.5 else "white")
        ax.set_xticks(range(len(cols_v)))
        ax.set_xticklabels(cols_v)
        ax.set_yticks(range(len(rows_v)))
        ax.set_yticklabels(rows_v)
        ax.set_xlabel(short_key(keys[1]))
        ax.set_ylabel(short_key(keys[0]))
        ax.set_title("median %s (%s)" % (title, BETTER.get(metric, "lower is better")), fontsize=9)
        fig.colorbar(im, ax=ax, shrink=0.8)
    fig.suptitle("%s: medians over seeds %s" % (s["scenario"], ", ".join(map(str, s["seeds"]))), fontsize=10)
    fig.tight_layout()
    return save(fig, out, "heatmap.png")


def metric_plots(s, out):
    keys = [k for k in s["grid"] if len(s["grid"][k]) > 1]
    if not keys:
        return None
    fig, axes = plt.subplots(len(keys), len(PANELS), figsize=(3.6 * len(PANELS), 3.1 * len(keys)), squeeze=False)
    for row, key in enumerate(keys):
        values = s["grid"][key]
        numeric = all(as_number(v) is not None for v in values)
        x_of = (lambda v: as_number(v)) if numeric else (lambda v: values.index(v))
        others = [k for k in s["grid"] if k != key]
        lines = {}
        for st in s["settings"]:
            lines.setdefault(tuple(st["setting"][k] for k in others), []).append(st)
        for i, (rest, group) in enumerate(lines.items()):
            group = sorted(group, key=lambda st: x_of(st["setting"][key]))
            label = ", ".join("%s=%s" % (short_key(k), v) for k, v in zip(others, rest)) or "all"
            for ax, (metric, title, _) in zip(axes[row], PANELS):
                pts = [(x_of(st["setting"][key]), st[metric]) for st in group if st[metric]["median"] is not None]
                if not pts:
                    continue
                x = np.array([p[0] for p in pts], dtype=float)
                med = np.array([p[1]["median"] for p in pts])
                err = np.array([[p[1]["median"] - p[1]["q1"] for p in pts], [p[1]["q3"] - p[1]["median"] for p in pts]])
                ax.errorbar(x, med, yerr=err, fmt="o-", capsize=3, color="C%d" % i, label=label)
        for ax, (metric, title, _) in zip(axes[row], PANELS):
            ax.set_xlabel(short_key(key))
            ax.set_title(title, fontsize=9)
            if not numeric:
                ax.set_xticks(range(len(values)))
                ax.set_xticklabels(values)
        if len(lines) > 1:
            axes[row][0].legend(fontsize=7)
    fig.suptitle("%s: medians and IQR over the seeds" % s["scenario"], fontsize=10)
    fig.tight_layout()
    return save(fig, out, "metrics.png")


SORT_JS = """
document.querySelectorAll('th').forEach((th, col) => th.addEventListener('click', () => {
  const body = th.closest('table').tBodies[0];
  const asc = th.dataset.asc !== '1'; th.dataset.asc = asc ? '1' : '0';
  const key = tr => { const t = tr.cells[col].dataset.v ?? tr.cells[col].textContent;
                      const n = parseFloat(t); return isNaN(n) ? t : n; };
  [...body.rows].sort((a, b) => { const x = key(a), y = key(b);
    return (x < y ? -1 : x > y ? 1 : 0) * (asc ? 1 : -1); }).forEach(tr => body.appendChild(tr));
}));
"""


def cell(st, digits):
    if st["median"] is None:
        return '<td data-v="Infinity">-</td>'
    return '<td data-v="%r">%.*f <small>(%.*f&ndash;%.*f)</small></td>' % (
        st["median"], digits, st["median"], digits, st["q1"], digits, st["q3"])


def main(out):
    with open(os.path.join(out, "sweep.json")) as f:
        s = json.load(f)
    figures = [p for p in (heatmap(s, out), metric_plots(s, out)) if p]
    keys = list(s["grid"])
    head = "".join("<th>%s</th>" % html.escape(short_key(k)) for k in keys) + "<th>runs ok</th>" + "".join(
        "<th>%s</th>" % html.escape(t) for _, t, _ in PANELS)
    rows = []
    for st in s["settings"]:
        rows.append("<tr>%s<td>%d/%d</td>%s<td><a href=\"runs/%s\">runs</a></td></tr>" % (
            "".join("<td>%s</td>" % html.escape(st["setting"][k]) for k in keys),
            st["statuses"].get("ok", 0), st["runs"], "".join(cell(st[m], d) for m, _, d in PANELS),
            html.escape(st["name"])))
    page = """<!doctype html><meta charset="utf-8"><title>murk sweep: {scenario}</title>
<style>body{{font-family:sans-serif;margin:1.5em}} table{{border-collapse:collapse}}
td,th{{border:1px solid #ccc;padding:3px 8px;text-align:right}} th{{cursor:pointer;background:#eee}}</style>
<h1>murk sweep: {scenario}</h1>
<p>Seeds {seeds}; grid {grid}. Per setting the median over the seeds, and in brackets the quartiles.
Click a column to sort. Every run's figures: <a href="sweep.csv">sweep.csv</a>; these: <a href="sweep.json">sweep.json</a>.</p>
<table><thead><tr>{head}<th>folder</th></tr></thead><tbody>{rows}</tbody></table>
{figures}
<script>{js}</script>
""".format(scenario=html.escape(s["scenario"]), seeds=", ".join(map(str, s["seeds"])),
           grid=html.escape(json.dumps(s["grid"])), head=head, rows="\n".join(rows),
           figures="".join('<p><img src="%s"></p>' % f for f in figures), js=SORT_JS)
    engines.write_atomically(os.path.join(out, "report.html"), page)


if __name__ == "__main__":
    main(sys.argv[1])
