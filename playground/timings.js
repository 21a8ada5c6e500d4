// The stage timings of an answer (its Server-Timing header) as one bar per stage, each
// element carrying data-stage and data-ms.

export function showTimings(container, timings) {
  container.textContent = '';
  const max = Math.max(...timings.map((t) => t.ms), 0.001);
  for (const t of timings) {
    const row = document.createElement('div');
    row.className = 'stage' + (t.name === 'total' ? ' total' : '');
    row.setAttribute('data-stage', t.name);
    row.setAttribute('data-ms', String(t.ms));
    const name = document.createElement('span');
    name.textContent = t.name;
    const bar = document.createElement('span');
    bar.className = 'bar';
    bar.style.width = `${(100 * t.ms) / max}%`;
    const ms = document.createElement('span');
    ms.className = 'ms';
    ms.textContent = `${t.ms.toFixed(2)}${t.desc ? ' ' + t.desc : ''}`;
    row.title = `${t.name}: ${t.ms} ms${t.desc ? ' (' + t.desc + ')' : ''}`;
    row.append(name, bar, ms);
    container.append(row);
  }
}
