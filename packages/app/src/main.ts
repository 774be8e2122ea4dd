import './style.css';
import { App, describe } from './app.ts';
import { installTestApi } from './test-api.ts';
import { SetupWizard } from './ui/setup-wizard.ts';

// ?characters=URL points the app at another character list (dev fixtures, a user's own cast).
const params = new URLSearchParams(location.search);
const charactersUrl = params.get('characters') ?? 'assets/characters/index.json';
const app = new App(charactersUrl);
const wizard = new SetupWizard(app);
installTestApi(app, wizard);
if (params.has('debug')) (window as unknown as { __app: App }).__app = app;
app.ready.catch((e: unknown) => {
  app.messages.error(`Sketch Express could not start: ${describe(e)}`);
  document.getElementById('app')?.setAttribute('aria-busy', 'false');
});
