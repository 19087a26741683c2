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
    await page.waitForFunction(() => window.mcrsim && window.mcrsim.scenes >= 1 && window.mcrsim.states > 3 && window.mcrsim.latest, null, { timeout: 60000 });
    console.log(`WebGL in software: ${await page.evaluate(() => window.mcrsim.softwareGl)}`);
    const state = () => page.evaluate(() => window.mcrsim.latest);
    const before = await state();
    assert.equal(before.type, 'state');

    // The page is slow where WebGL runs in software on a loaded machine: each step waits (up to 30 s) for the
    // state to show what the keys asked for, instead of assuming a frame rate.
    const waitState = (predicate, arg) => page.waitForFunction(predicate, arg, { timeout: 30000, polling: 100 });

    // Insert: hold W: the page commands 10 mm/s; hold on for 2 s of simulated time, then release.
    await page.keyboard.down('w');
    const holding = await (await waitState(() => window.mcrsim.latest.command.insertion_speed === 0.01 && window.mcrsim.latest)).jsonValue();
    await waitState(t => window.mcrsim.latest.t > t + 2, holding.t);
    await page.keyboard.up('w');
    const released = await (await waitState(() => window.mcrsim.latest.command.insertion_speed === 0 && window.mcrsim.latest)).jsonValue();
    const gained = released.inserted_length - before.inserted_length;
    console.log(`inserted ${(gained * 1000).toFixed(1)} mm while W was held (real-time factor ${released.real_time_factor.toFixed(2)})`);
    assert.ok(gained > 0.015, `inserted length grew by ${gained} m (10 mm/s for more than 2 s)`);

    // Turn the field: hold the down arrow (inclination, 60 deg/s) until the applied field has turned by 30 deg.
    const angle = (a, b) => Math.acos(Math.max(-1, Math.min(1, (a[0] * b[0] + a[1] * b[1] + a[2] * b[2]) / (Math.hypot(...a) * Math.hypot(...b))))) * 180 / Math.PI;
    const field0 = released.field;
    await page.keyboard.down('ArrowDown');
    await waitState(([f, turn]) => {
      const b = window.mcrsim.latest.field;
      const c = (f[0] * b[0] + f[1] * b[1] + f[2] * b[2]) / (Math.hypot(...f) * Math.hypot(...b));
      return Math.acos(Math.max(-1, Math.min(1, c))) * 180 / Math.PI > turn;
    }, [field0, 30]);
    await page.keyboard.up('ArrowDown');
    const turned = await state();
    console.log(`field turned by ${angle(field0, turned.field).toFixed(1)} deg by the down arrow, |b| ${Math.hypot(...turned.field)} T`);
    assert.ok(Math.abs(Math.hypot(...turned.field) - Math.hypot(...field0)) < 1e-12, 'the arrow keys turn the field, its magnitude stays');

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
    await waitState(t => window.mcrsim.latest.t > t, t0);  // the simulation goes on after the garbage

    // Rates at real time: states received and frames drawn per second over 3 s.
    const s0 = await page.evaluate(() => window.mcrsim.received);
    await sleep(3000);
    const s1 = await page.evaluate(() => window.mcrsim.received);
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

    // The report at the end: the session pauses, and a JSON and a PNG are downloaded.
    const downloads = [];
    page.on('download', d => downloads.push(d.suggestedFilename()));
    await page.click('#report');
    const report = await (await page.waitForFunction(() => window.mcrsim.report, null, { timeout: 30000 })).jsonValue();
    await waitState(() => window.mcrsim.latest.paused === true);
    for (let i = 0; i < 100 && downloads.length < 2; ++i) await sleep(100);
    assert.deepEqual(downloads.sort(), ['mcrsim-report.json', 'mcrsim-report.png']);
    assert.equal(report.scene, 'aortic_arch_medium');
    assert.equal(report.target, 'BCA');
    assert.ok(report.fluoroscopy_time > 0 && report.simulated_time > 0);
    assert.deepEqual(browserErrors, []);
  } finally {
    await context.close();
  }
})().catch(e => { console.error(e); process.exit(1); });
