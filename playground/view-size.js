// The views' size: both at the scene's aspect, as wide as the page allows.

// requestDraw: the WebGL view draws again at the new size.
export function setupViewSize(app, requestDraw) {
  const { ui } = app;

  function layout() {
    const a = app.aspect();
    const frame = ui.glFrame;
    const available = frame.clientWidth;
    const maxHeight = window.innerWidth > 900 ? window.innerHeight * 0.6 : window.innerHeight * 0.45;
    // Content sizes (the 1px border outside them, style.css): the canvas keeps the scene's aspect
    // to the pixel, since the projection is the scene's.
    const width = Math.floor(Math.max(60, Math.min(available - 2, maxHeight * a)));
    for (const e of [ui.renderImage, ui.canvas]) {
      e.style.width = `${width}px`;
      e.style.height = `${Math.max(1, Math.round(width / a))}px`;
    }
    requestDraw();
  }
  new ResizeObserver(layout).observe(document.querySelector('.views'));
  window.addEventListener('resize', layout);

  return { layout };
}
