// Umbra report: records console errors, uncaught exceptions and failed loads from the start
// of the page. With `#selftest` in the URL it also checks, once the page has loaded, that
// every image decoded and that the 3-D canvas drew something other than its background,
// and writes the result as JSON into a pre element with id umbra-selftest (read by the browser test).
(function () {
  'use strict';
  var errors = [];
  window.__umbraErrors = errors;
  var original = console.error;
  console.error = function () {
    errors.push(Array.prototype.map.call(arguments, String).join(' '));
    return original.apply(console, arguments);
  };
  window.addEventListener('error', function (e) {
    var t = e.target;
    if (t && t !== window && (t.src || t.href)) {
      errors.push('failed to load ' + String(t.src || t.href).slice(0, 120));
    } else {
      errors.push('uncaught: ' + e.message + ' (' + e.filename + ':' + e.lineno + ')');
    }
  }, true);
  window.addEventListener('unhandledrejection', function (e) {
    errors.push('unhandled rejection: ' + e.reason);
  });
  if (!/selftest/.test(location.hash)) return;

  function rgb(hex) {
    var n = parseInt(hex.slice(1), 16);
    return [(n >> 16) & 255, (n >> 8) & 255, n & 255];
  }

  function check(tries) {
    var view = window.__umbraView;
    if ((!view || view.frames < 2) && tries < 100) {
      setTimeout(function () { check(tries + 1); }, 50);
      return;
    }
    var out = { errors: errors, images: 0, images_loaded: 0, canvas: false, frames: view ? view.frames : 0 };
    var imgs = Array.prototype.slice.call(document.images);
    out.images = imgs.length;
    out.images_loaded = imgs.filter(function (i) { return i.complete && i.naturalWidth > 0; }).length;
    out.broken_images = imgs.filter(function (i) { return !(i.complete && i.naturalWidth > 0); })
      .map(function (i) { return i.alt; });
    var cv = document.querySelector('#view3d canvas');
    if (cv && view) {
      try {
        // Move the time slider to the middle of the mission, as a user would.
        var slider = document.getElementById('view3d-step');
        slider.value = String(Math.floor(Number(slider.max) / 2));
        slider.dispatchEvent(new Event('input'));
        out.step = view.step;
        out.world = view.world || null;
        out.canvas = true;
        out.canvas_width = cv.width;
        out.canvas_height = cv.height;
        var c2 = document.createElement('canvas');
        c2.width = cv.width;
        c2.height = cv.height;
        var g = c2.getContext('2d');
        g.drawImage(cv, 0, 0);
        var px = g.getImageData(0, 0, c2.width, c2.height).data;
        var bg = rgb(view.background);
        var drawn = 0;
        for (var k = 0; k < px.length; k += 4) {
          if (Math.abs(px[k] - bg[0]) > 24 || Math.abs(px[k + 1] - bg[1]) > 24 || Math.abs(px[k + 2] - bg[2]) > 24) {
            drawn++;
          }
        }
        // Every node on screen at the first camera, and its name on hover.
        var rect = cv.getBoundingClientRect();
        out.nodes = view.nodeCount || 0;
        out.nodes_on_screen = 0;
        for (var j = 0; view.nodeScreen && j < out.nodes; j++) {
          var q = view.nodeScreen(j);
          if (q && q[0] >= 0 && q[0] <= rect.width && q[1] >= 0 && q[1] <= rect.height) out.nodes_on_screen++;
        }
        var q0 = view.nodeScreen && view.nodeScreen(0);
        if (q0) {
          cv.dispatchEvent(new PointerEvent('pointermove', {
            clientX: rect.left + q0[0] + 3, clientY: rect.top + q0[1] - 2, bubbles: true,
          }));
          var tip = document.querySelector('#view3d .view3d-tip');
          out.hover = tip && tip.style.display !== 'none' ? tip.textContent : null;
        }
        out.pixels = px.length / 4;
        out.non_background = drawn;
      } catch (e) {
        errors.push('self-test: ' + e);
      }
    }
    var pre = document.createElement('pre');
    pre.id = 'umbra-selftest';
    pre.textContent = JSON.stringify(out);
    document.body.appendChild(pre);
  }

  window.addEventListener('load', function () { setTimeout(function () { check(0); }, 0); });
})();
