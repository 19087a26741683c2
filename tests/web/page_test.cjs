// Loads the page of `mcrsim serve` in headless chromium, waits for the scene, steers with the keyboard
// (insert, turn the field) and checks the state follows, sends garbage over a WebSocket and checks the error,
// takes a screenshot, and prints the measured frame and state rates.
const { chromium } = require('playwright-core');
const assert = require('node:assert/strict');

const url = process.env.MCRSIM_URL;
const sleep = ms => new Promise(r => setTimeout(r, ms));

(async () => {
  const context = await chromium.launchPersistentContext(process.env.MCRSIM_PROFILE, {
    executablePath: process.env.MCRSIM_CHROMIUM,
    headless: true,
    viewport: { width: 1400, height: 820 },
    args: ['--headless', '--no-sandbox', '--disable-gpu', '--disable-quic', '--no-first-run', '--disable-background-networking',
      '--disable-component-update', '--disable-sync', '--enable-unsafe-swiftshader'],
  });
  const browserErrors = [];
  try {
    const page = context.pages()[0] || await context.newPage();
    page.on('pageerror', e => browserErrors.push(String(e)));
    await page.goto(url);
    await page.waitForFunction(() => window.mcrsim && window.mcrsim.scenes >= 1 && window.mcrsim.states > 3, null, { timeout: 60000 });
    const state = () => page.evaluate(() => window.mcrsim.state);
    const before = await state();
    assert.equal(before.type, 'state');

    // Insert: hold W for 1.5 s at real time (10 mm/s).
    await page.keyboard.down('w');
    await sleep(1500);
    await page.keyboard.up('w');
    await sleep(300);
    const inserted = await state();
    const gained = inserted.inserted_length - before.inserted_length;
    console.log(`inserted ${(gained * 1000).toFixed(1)} mm while W was held 1.5 s`);
    assert.ok(gained > 0.005, `inserted length grew by ${gained} m`);

    // Turn the field: hold the left arrow for 1 s (60 deg/s of azimuth).
    await page.keyboard.down('ArrowLeft');
    await sleep(1000);
    await page.keyboard.up('ArrowLeft');
    await sleep(300);
    const turned = await state();
    const a = inserted.field, b = turned.field;
    const dot = a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
    const angle = Math.acos(Math.max(-1, Math.min(1, dot / (Math.hypot(...a) * Math.hypot(...b))))) * 180 / Math.PI;
    console.log(`field turned by ${angle.toFixed(1)} deg while the left arrow was held 1 s`);
    assert.ok(angle > 20, `the field turned by ${angle} deg`);

    // Garbage over a second WebSocket: an error comes back, and the session goes on.
    const error = await page.evaluate(() => new Promise((resolve, reject) => {
      const ws = new WebSocket(`ws://${location.host}/ws`);
      ws.onopen = () => ws.send('{"type": garbage');
      ws.onmessage = e => { const m = JSON.parse(e.data); if (m.type === 'error') { resolve(m.message); ws.close(); } };
      setTimeout(() => reject(new Error('no error message')), 10000);
    }));
    console.log(`garbage answered: ${error}`);
    assert.match(error, /not valid JSON/);
    const t0 = (await state()).t;
    await sleep(500);
    assert.ok((await state()).t > t0, 'the simulation goes on after the garbage');

    // Rates at real time: states received and frames drawn per second over 3 s.
    const s0 = await page.evaluate(() => window.mcrsim.states);
    await sleep(3000);
    const s1 = await page.evaluate(() => window.mcrsim.states);
    const fps = await page.evaluate(() => window.mcrsim.fps);
    const realtime = await state();
    // Server speed while streaming: as fast as possible for 3 s.
    await page.selectOption('#speed', '0');
    await sleep(3000);
    const fast = await state();
    await page.selectOption('#speed', '1');
    console.log(JSON.stringify({
      states_per_second_received: (s1 - s0) / 3, server_state_rate: realtime.state_rate, page_fps: fps,
      real_time_factor_at_real_time: realtime.real_time_factor, steps_per_second_at_real_time: realtime.steps_per_second,
      steps_per_second_as_fast_as_possible: fast.steps_per_second, real_time_factor_as_fast_as_possible: fast.real_time_factor,
    }));
    assert.ok(s1 > s0, 'states keep arriving');

    await page.keyboard.press('3');  // follow the tip: a close view of the tube and the magnets
    await page.keyboard.press('1');
    await page.keyboard.down('c');   // contrast in the fluoroscopy view
    await sleep(400);
    await page.screenshot({ path: process.env.MCRSIM_SCREENSHOT });
    await page.keyboard.up('c');
    console.log(`screenshot: ${process.env.MCRSIM_SCREENSHOT}`);
    assert.deepEqual(browserErrors, []);
  } finally {
    await context.close();
  }
})().catch(e => { console.error(e); process.exit(1); });
