// The example picker: the list from playground/examples.json (?example=NAME picks one at
// load), each example's scene fetched when picked.

export function setupExamples(app) {
  const { ui } = app;
  let examples = [];

  async function loadAll() {
    try {
      const response = await fetch(new URL('playground/examples.json', document.baseURI));
      examples = await response.json();
    } catch (e) {
      app.say(`Could not load the example list: ${e.message}`);
      return;
    }
    ui.example.textContent = '';
    for (const ex of examples) ui.example.append(new Option(ex.title, ex.name));
    const wanted = new URLSearchParams(location.search).get('example');
    if (wanted && examples.some((e) => e.name === wanted)) ui.example.value = wanted;
    await load(ui.example.value);
  }

  // The picker says the scene is now the uploaded model, not the example it was.
  function showUploaded(fileName) {
    let option = ui.example.querySelector('option[value=""]');
    if (!option) {
      option = new Option('', '');
      ui.example.prepend(option);
    }
    option.textContent = `Your model: ${fileName}`;
    ui.example.value = '';
    ui.exampleDescription.textContent = 'Your model, stored on the server once and used by its id (ref); pick an example to go back.';
  }

  async function load(name) {
    if (!name) return;
    ui.example.querySelector('option[value=""]')?.remove();
    const ex = examples.find((e) => e.name === name);
    ui.exampleDescription.textContent = ex?.description || '';
    try {
      const response = await fetch(new URL(`playground/examples/${encodeURIComponent(name)}.json`, document.baseURI));
      if (!response.ok) throw new Error(`${response.status} ${response.statusText}`);
      app.scene = await response.json();
    } catch (e) {
      app.say(`Could not load example ${name}: ${e.message}`);
      return;
    }
    app.say(`Loaded example: ${ex?.title || name}`);
    app.sceneChanged('load');
  }
  ui.example.addEventListener('change', () => load(ui.example.value));

  return { loadAll, showUploaded };
}
