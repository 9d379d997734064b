// The report page's own script: draws the page from the data the engine
// embedded in #aerotune-data (docs/report.md). Every number comes from that
// data; this script only lays it out and hands the figures to plotly.js.
(function () {
  'use strict';

  const data = JSON.parse(document.getElementById('aerotune-data').textContent);
  const analysis = data.analysis;
  const root = document.getElementById('report');

  // ---- small DOM helpers ----------------------------------------------
  function el(tag, attrs, children) {
    const e = document.createElement(tag);
    for (const [k, v] of Object.entries(attrs || {})) {
      if (v === undefined || v === null) continue;
      if (k === 'text') e.textContent = v;
      else if (k === 'class') e.className = v;
      else e.setAttribute(k, v);
    }
    for (const c of children || []) e.appendChild(typeof c === 'string' ? document.createTextNode(c) : c);
    return e;
  }

  // As the analyze text table prints: `digits` significant digits.
  function fmtNumber(v, digits) {
    if (typeof v !== 'number') return null;
    const s = Number(v.toPrecision(digits));
    return String(s);
  }

  // The notes of an analyze entry by field: {"gain_margin_db": "+inf (no phase crossover)"}.
  function notesByField(entry) {
    const out = {};
    for (const n of entry.notes || []) {
      const i = n.indexOf(': ');
      if (i > 0) out[n.slice(0, i)] = n.slice(i + 2);
    }
    return out;
  }

  const unstableModels = new Set(analysis.models.filter((m) => !m.stable).map((m) => m.name));

  // A table cell for entry[field]: the number as analyze prints it, or why
  // there is none ("unstable", an infinity with its note).
  function numberCell(entry, field, path, digits, model) {
    const v = entry[field];
    const td = el('td', { class: 'num', 'data-path': path + '.' + field, 'data-digits': String(digits) });
    if (typeof v === 'number') {
      td.textContent = fmtNumber(v, digits);
      return td;
    }
    const note = notesByField(entry)[field];
    if (note && /^[+-]?inf/.test(note)) {
      td.textContent = note.startsWith('-') ? '−∞' : '∞';
      td.title = note;
    } else if (model && unstableModels.has(model)) {
      td.textContent = 'unstable';
      td.className += ' fail';
      td.title = note || 'the closed loop is unstable';
    } else {
      td.textContent = '—';
      if (note) td.title = note;
    }
    td.setAttribute('data-null', 'true');
    return td;
  }

  function table(headers, rows, cls) {
    return el('table', { class: cls || '' }, [
      el('thead', {}, [el('tr', {}, headers.map((h) => el('th', { text: h })))]),
      el('tbody', {}, rows),
    ]);
  }

  // ---- colours: one per model, the same in every figure ----------------
  const palette = ['#1f77b4', '#ff7f0e', '#2ca02c', '#9467bd', '#8c564b', '#e377c2', '#17becf', '#bcbd22', '#7f7f7f'];
  const colours = {};
  analysis.models.forEach((m, i) => { colours[m.name] = palette[i % palette.length]; });
  function colourOf(group) {
    if (!(group in colours)) colours[group] = palette[Object.keys(colours).length % palette.length];
    return colours[group];
  }
  function translucent(hex, alpha) {
    const n = parseInt(hex.slice(1), 16);
    return `rgba(${(n >> 16) & 255},${(n >> 8) & 255},${n & 255},${alpha})`;
  }

  // ---- the header --------------------------------------------------------
  const r = data.report;
  root.appendChild(el('h1', { text: 'aerotune report: ' + r.spec_name }));
  if (r.description) root.appendChild(el('p', { class: 'description', text: r.description }));

  function verdict() {
    const parts = [];
    const num = (v) => (typeof v === 'number' ? fmtNumber(v, 4) : '—');
    parts.push('soft ' + num(analysis.soft));
    parts.push('hard ' + num(analysis.hard));
    let text = parts.join(', ') + (analysis.feasible ? ' (feasible)' : ' (INFEASIBLE)');
    const failing = analysis.goals.filter((g) => g.hard && !g.met);
    if (failing.length) {
      text += ': fails ' + failing.map((g) => `${g.name} on ${g.model}`).join(', ');
    }
    if (unstableModels.size) text += '; closed loop unstable on ' + [...unstableModels].join(', ');
    return el('p', { id: 'verdict', class: 'verdict ' + (analysis.feasible && !unstableModels.size ? 'pass' : 'fail'), text });
  }
  root.appendChild(verdict());

  const meta = [
    ['spec', `${r.spec}` + (r.spec_hash ? ` (${r.spec_hash})` : '')],
    ['models', r.models.map((m) => `${m.name} (${m.file})`).join(', ')],
    ['gains', r.gains.file ? r.gains.file : 'the spec\'s start values (no --gains)'],
  ];
  const p = r.gains.provenance;
  if (p) {
    const bits = [];
    if (p.spec) bits.push('tuned from ' + p.spec);
    if (p.spec_hash) bits.push(p.spec_hash === r.spec_hash ? 'same spec contents' : `spec hash ${p.spec_hash} differs from this spec's`);
    if (p.engine) bits.push(p.engine);
    if (p.backend) bits.push(p.backend);
    if (p.seed !== undefined && p.seed !== null) bits.push('seed ' + p.seed);
    if (p.created) bits.push(p.created);
    meta.push(['provenance', bits.join(', ') || 'none recorded']);
  }
  meta.push(['made by', `${r.engine}; charts: ${r.charting_library}`]);
  root.appendChild(el('table', { class: 'meta' }, [el('tbody', {}, meta.map(([k, v]) =>
    el('tr', {}, [el('th', { text: k }), el('td', { text: v })])))]));
  for (const w of r.warnings || []) root.appendChild(el('p', { class: 'warning', text: w }));

  // ---- contents ----------------------------------------------------------
  const sections = [
    ['goals', 'Goals'], ['closed-loop', 'Closed loop'], ['margins', 'Margins'], ['steps', 'Command steps'],
    ['goal-figures', 'Goal figures'], ['loop-figures', 'Loop Bode plots'],
  ];
  const figSections = { sweep: 'Sweep', simulation: 'Simulation', fsf: 'Relay step estimate' };
  for (const [key, title] of Object.entries(figSections)) {
    if (data.figures.some((f) => f.section === key)) sections.push([key + '-figures', title]);
  }
  root.appendChild(el('nav', {}, sections.map(([id, t]) => el('a', { href: '#' + id, text: t }))));

  // ---- tables --------------------------------------------------------------
  const figureOfGoal = {};
  for (const f of data.figures) if (typeof f.goal === 'number') figureOfGoal[f.goal] = f.id;

  const goalNames = [];
  for (const g of analysis.goals) if (!goalNames.includes(g.name)) goalNames.push(g.name);
  root.appendChild(el('h2', { id: 'goals', text: 'Goals' }));
  root.appendChild(el('p', { class: 'hint', text: 'Every goal on every model: a value <= 1 meets the goal. Each row links to the goal\'s figure.' }));
  root.appendChild(table(['goal', 'kind', 'model', 'type', 'value', '', 'where', 'figure'],
    analysis.goals.map((g, i) => {
      const gi = data.goal_indices[i];
      const fig = figureOfGoal[gi];
      return el('tr', { class: g.hard && !g.met ? 'fail' : '' }, [
        el('td', { text: g.name }), el('td', { text: g.kind }), el('td', { text: g.model }),
        el('td', { text: g.hard ? 'hard' : 'soft' }),
        numberCell(g, 'value', 'goals.' + i, 4, g.model),
        el('td', { class: g.hard ? (g.met ? 'pass' : 'fail') : '', text: g.hard ? (g.met ? 'pass' : 'FAIL') : '' }),
        el('td', { text: g.where }),
        el('td', {}, fig ? [el('a', { href: '#' + fig, class: 'figure-link', 'data-figure': fig, text: 'figure' })] : []),
      ]);
    }), 'goals'));

  root.appendChild(el('h2', { id: 'closed-loop', text: 'Closed loop' }));
  root.appendChild(table(['model', 'stable', 'spectral radius', 'min decay 1/s'],
    analysis.models.map((m, i) => el('tr', { class: m.stable ? '' : 'fail' }, [
      el('td', { text: m.name }), el('td', { class: m.stable ? 'pass' : 'fail', text: m.stable ? 'yes' : 'NO' }),
      numberCell(m, 'spectral_radius', 'models.' + i, 9), numberCell(m, 'min_decay_rate', 'models.' + i, 4),
    ]))));

  root.appendChild(el('h2', { id: 'margins', text: 'Margins at each analysis point' }));
  root.appendChild(el('p', { class: 'hint', text: 'Loop at a time, every other loop closed: classical gain margins (up, and down), phase margin, the symmetric disk margin and the margins it guarantees, peak |S|. The point links to its Bode plot.' }));
  root.appendChild(table(['point', 'model', 'GM dB', 'at Hz', 'GMdown', 'PM deg', 'at Hz', 'disk', 'diskGM', 'diskPM', '|S| dB'],
    analysis.loops.map((l, i) => {
      const path = 'loops.' + i;
      return el('tr', {}, [
        el('td', {}, [el('a', { href: '#loop-' + l.point, text: l.point })]), el('td', { text: l.model }),
        numberCell(l, 'gain_margin_db', path, 4, l.model), numberCell(l, 'gm_crossover_hz', path, 4, l.model),
        numberCell(l, 'gain_margin_down_db', path, 4, l.model), numberCell(l, 'phase_margin_deg', path, 4, l.model),
        numberCell(l, 'pm_crossover_hz', path, 4, l.model), numberCell(l, 'disk_margin', path, 3, l.model),
        numberCell(l, 'disk_gain_margin_db', path, 3, l.model), numberCell(l, 'disk_phase_margin_deg', path, 3, l.model),
        numberCell(l, 'peak_sensitivity_db', path, 4, l.model),
      ]);
    })));

  root.appendChild(el('h2', { id: 'steps', text: 'Command steps (unit step)' }));
  root.appendChild(table(['axis', 'model', 't90 s', 'overshoot %', 'settling s', 'peak actuator'],
    analysis.steps.map((s, i) => {
      const path = 'steps.' + i;
      return el('tr', {}, [
        el('td', { text: s.axis }), el('td', { text: s.model }),
        numberCell(s, 't90_s', path, 4, s.model), numberCell(s, 'overshoot_pct', path, 4, s.model),
        numberCell(s, 'settling_time_s', path, 4, s.model), numberCell(s, 'peak_actuator', path, 4, s.model),
      ]);
    })));

  // ---- figures ---------------------------------------------------------------
  function axisName(kind, i) { return kind + (i === 0 ? '' : String(i + 1)); }

  function traces(figure) {
    const out = [];
    const shown = new Set();
    const shownGroups = new Set();
    figure.panels.forEach((panel, i) => {
      const xa = axisName('x', i), ya = axisName('y', i);
      for (const s of panel.series) {
        const t = { type: 'scatter', x: s.x, y: s.y, xaxis: xa, yaxis: ya, name: s.name, legendgroup: s.group };
        const colour = colourOf(s.group);
        const legendKey = s.group + '|' + s.role;
        let legend = !shown.has(legendKey);
        switch (s.role) {
          case 'measured':
            Object.assign(t, { mode: s.mode || 'lines', line: { color: colour, width: 1.6 } });
            break;
          case 'reference':
            Object.assign(t, { mode: 'lines', line: { color: s.group === 'reference' ? '#444' : colour, width: 1.4, dash: 'dash' } });
            break;
          case 'secondary':
            Object.assign(t, { mode: 'lines', line: { color: colour, width: 1.2, dash: 'dot' } });
            legend = !shownGroups.has(s.group);  // a model's secondary signal toggles with the model
            break;
          case 'bound':
            Object.assign(t, { mode: 'lines', line: { color: '#000', width: 2 } });
            break;
          case 'limit':
            Object.assign(t, { mode: 'lines', line: { color: '#888', width: 1, dash: 'dashdot' } });
            break;
          case 'violation':
            Object.assign(t, { mode: 'lines', fill: 'toself', fillcolor: 'rgba(214,39,40,0.14)', line: { width: 0 }, hoverinfo: 'skip', name: 'violates the goal' });
            break;
          case 'gap':
            Object.assign(t, { mode: 'lines', fill: 'toself', fillcolor: translucent(colour, 0.12), line: { width: 0 }, hoverinfo: 'skip' });
            legend = false;
            break;
          case 'band':
            Object.assign(t, { mode: 'lines', fill: 'toself', fillcolor: 'rgba(120,120,120,0.25)', line: { width: 0 }, hoverinfo: 'skip' });
            break;
          case 'markers':
            Object.assign(t, { mode: 'markers', marker: { color: colour, size: 8, symbol: 'circle-open', line: { width: 2 } }, hovertext: s.labels, hoverinfo: 'text' });
            if (s.group === 'stop') Object.assign(t, { mode: 'markers+text', text: s.labels, textposition: 'top center', marker: { color: '#2a2', size: 12, symbol: 'star' } });
            legend = s.group === 'stop' && legend;
            break;
          case 'worst':
            Object.assign(t, { mode: s.hover_only ? 'markers' : 'markers+text', marker: { color: '#d62728', size: 11, symbol: 'x-thin-open', line: { width: 3, color: '#d62728' } }, text: s.labels, hovertext: s.labels, hoverinfo: 'text', textposition: 'top center', textfont: { size: 10, color: '#a11' } });
            legend = false;
            break;
          case 'poles':
            Object.assign(t, { mode: 'markers', marker: { color: colour, size: 8, symbol: 'x' }, hovertemplate: 's = %{x:.4g} %{y:+.4g}i<extra>' + s.name + '</extra>' });
            break;
          default:
            Object.assign(t, { mode: 'lines' });
        }
        if (s.role === 'measured' && !t.hovertemplate) {
          t.hovertemplate = s.f
            ? '%{y:.4g} dB, %{x:.4g} deg at %{customdata:.4g} Hz<extra>' + s.name + '</extra>'
            : '%{y:.4g} at %{x:.4g}<extra>' + s.name + '</extra>';
          if (s.f) t.customdata = s.f;
          if (s.labels) { t.hovertext = s.labels; t.hovertemplate = '%{y:.4g} at %{x:.4g}: %{hovertext}<extra>' + s.name + '</extra>'; }
        }
        t.showlegend = legend;
        if (legend) {
          shown.add(legendKey);
          shownGroups.add(s.group);
        }
        out.push(t);
      }
    });
    return out;
  }

  const rowHeight = 300;
  function layout(figure) {
    const n = figure.panels.length;
    const cols = Math.max(1, Math.min(figure.columns || 1, n));
    const rows = Math.ceil(n / cols);
    const height = rows * rowHeight + 40;
    const lay = {
      height, margin: { l: 60, r: 20, t: 40, b: 50 }, hovermode: 'closest',
      legend: { orientation: 'h', x: 0, y: -40 / height, yanchor: 'top' },
      annotations: [], font: { size: 11 },
      paper_bgcolor: '#fff', plot_bgcolor: '#fff',
    };
    lay.height = height + 40;
    const gx = 0.07, gy = 70 / height;
    figure.panels.forEach((panel, i) => {
      const row = Math.floor(i / cols), col = i % cols;
      const x0 = col / cols + (col > 0 ? gx / 2 : 0), x1 = (col + 1) / cols - (col < cols - 1 ? gx / 2 : 0);
      const y1 = 1 - row / rows - (row > 0 ? gy / 2 : 0), y0 = 1 - (row + 1) / rows + (row < rows - 1 ? gy / 2 : 0);
      const xa = 'xaxis' + (i === 0 ? '' : i + 1), ya = 'yaxis' + (i === 0 ? '' : i + 1);
      lay[xa] = { domain: [x0, x1], anchor: axisName('y', i), type: panel.x.log ? 'log' : 'linear', title: { text: panel.x.label, standoff: 4 }, showgrid: true, gridcolor: '#e5e5e5', zeroline: false, showline: true, linecolor: '#999', mirror: true, exponentformat: 'power' };
      lay[ya] = { domain: [y0, y1], anchor: axisName('x', i), type: panel.y.log ? 'log' : 'linear', title: { text: panel.y.label, standoff: 4 }, showgrid: true, gridcolor: '#e5e5e5', zeroline: false, showline: true, linecolor: '#999', mirror: true };
      if (panel.x_range) lay[xa].range = panel.x_range;
      if (panel.y_range) lay[ya].range = panel.y_range;
      lay.annotations.push({ text: '<b>' + panel.title + '</b>', xref: 'paper', yref: 'paper', x: (x0 + x1) / 2, y: y1, xanchor: 'center', yanchor: 'bottom', showarrow: false, font: { size: 12 } });
      // Labelled markers (a loop's margins, as analyze reports them): one
      // line per model, in its colour, stacked in the panel's corner that
      // the curves leave most empty, so that they stay apart however close
      // the models' crossovers lie (the markers carry the same on hover).
      const labelled = panel.series.filter((s) => s.show_label);
      if (labelled.length) {
        const lx = (v) => (panel.x.log ? Math.log10(v) : v), ly = (v) => (panel.y.log ? Math.log10(v) : v);
        const pts = [];
        for (const s of panel.series) {
          if (s.role !== 'measured') continue;
          s.x.forEach((v, k) => { if (v !== null && s.y[k] !== null && (!panel.x.log || v > 0)) pts.push([lx(v), ly(s.y[k])]); });
        }
        const ext = (k) => [Math.min(...pts.map((p) => p[k])), Math.max(...pts.map((p) => p[k]))];
        const [xmin, xmax] = ext(0), [ymin, ymax] = ext(1);
        const corners = [[1, 1], [0, 1], [1, 0], [0, 0]];  // [right?, top?], first the top right
        const crowd = ([r, t]) => pts.filter(([x, y]) => {
          const u = (x - xmin) / (xmax - xmin || 1), v = (y - ymin) / (ymax - ymin || 1);
          return (r ? u > 0.55 : u < 0.45) && (t ? v > 0.7 : v < 0.3);
        }).length;
        const [r, t] = corners.reduce((best, c) => (crowd(c) < crowd(best) ? c : best));
        labelled.forEach((s, k) => {
          lay.annotations.push({
            text: s.labels[0], xref: axisName('x', i) + ' domain', yref: axisName('y', i) + ' domain',
            x: r ? 0.99 : 0.01, y: t ? 0.98 : 0.02, xanchor: r ? 'right' : 'left', yanchor: t ? 'top' : 'bottom',
            yshift: (t ? -1 : 1) * 15 * (t ? k : labelled.length - 1 - k), showarrow: false,
            font: { size: 10, color: colourOf(s.group) }, bgcolor: 'rgba(255,255,255,0.85)',
          });
        });
      }
    });
    return lay;
  }

  const sectionTitles = {
    goals: ['goal-figures', 'Goal figures', 'Each goal in the manner of viewGoal: the measured curve of every model against its bound, the region that violates it shaded, the worst point marked.'],
    loops: ['loop-figures', 'Loop Bode plots', 'Per analysis point, every model: |L| and the phase of L, the gain margin at every phase crossover and the phase margin at every gain crossover marked (hover for the numbers; the same as the margins table).'],
    sweep: ['sweep-figures', 'Sweep', ''],
    simulation: ['simulation-figures', 'Simulation', ''],
    fsf: ['fsf-figures', 'Relay step estimate', ''],
  };
  const containers = {};
  for (const f of data.figures) {
    if (!containers[f.section]) {
      const [id, title, hint] = sectionTitles[f.section] || [f.section + '-figures', f.section, ''];
      root.appendChild(el('h2', { id, text: title }));
      if (hint) root.appendChild(el('p', { class: 'hint', text: hint }));
      containers[f.section] = root.appendChild(el('div', { class: 'figures' }));
    }
  }

  const plots = [];
  const config = { responsive: true, displaylogo: false, toImageButtonOptions: { format: 'svg' } };
  for (const f of data.figures) {
    const notes = [];
    for (const p of f.panels) for (const n of p.notes || []) notes.push(p.title + ': ' + n);
    const div = el('div', { class: 'plot', 'data-figure': f.id });
    containers[f.section].appendChild(el('section', { class: 'figure', id: f.id }, [
      el('h3', { text: f.title }), el('p', { class: 'caption', text: f.caption }), div,
      ...(notes.length ? [el('ul', { class: 'notes' }, notes.map((n) => el('li', { text: n })))] : []),
    ]));
    if (!f.panels.length) {
      div.appendChild(el('p', { class: 'warning', text: 'nothing to draw' }));
      continue;
    }
    plots.push(Plotly.newPlot(div, traces(f), layout(f), config).then(() => div));
  }

  function showError(e) {
    console.error('aerotune report:', e);
    root.insertBefore(el('p', { class: 'warning', text: 'The page failed to draw: ' + e }), root.firstChild);
  }

  // #aerotune-svg-export: every figure as standalone SVG, into the DOM for a
  // headless browser's --dump-dom (aerotune report --svg-dir).
  function exportSvg(divs) {
    const status = el('div', { id: 'aerotune-svg-status', hidden: 'hidden' });
    return Promise.all(divs.map((div) => Plotly.toImage(div, {
      format: 'svg', imageDataOnly: true, width: div._fullLayout.width, height: div._fullLayout.height,
    }).then((svg) => {
      document.body.appendChild(el('pre', { class: 'aerotune-svg', hidden: 'hidden', 'data-figure': div.dataset.figure, text: encodeURIComponent(svg) }));
    }))).then(() => {
      status.setAttribute('data-count', String(divs.length));
      status.setAttribute('data-done', 'true');
      document.body.appendChild(status);
    }).catch((e) => {
      status.setAttribute('data-error', String(e));
      document.body.appendChild(status);
      throw e;
    });
  }

  Promise.all(plots).then((divs) => {
    document.body.setAttribute('data-rendered', String(divs.length));
    if (location.hash === '#aerotune-svg-export') return exportSvg(divs);
    return null;
  }).catch(showError);
})();
