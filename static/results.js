// The results page: draw each figure from the JSON embedded in the page (no request other
// than plotly.min.js from this server), fit the zones plots to their legend, and lay the
// plots out for A4 when printing.
(function () {
  "use strict";
  var holder = document.getElementById("figures-data");
  if (!holder || typeof Plotly === "undefined") return;
  var figures = JSON.parse(holder.textContent);
  var drawn = [];
  var pending = [];
  var printing = false;

  // A zones plot (equal axes, legend under the plot area in container coordinates): make
  // the bottom margin as tall as the legend plus the x axis' ticks and title, and the
  // figure tall enough for a square plot area of its width (at most 70 % of the window's
  // height), so a long legend on a phone never squeezes or covers the plot.
  //
  // The wind column (the annotations app/plots/marks.py names wind-*, placed in px from the
  // plot area's top left corner) moves under the x axis, above the legend: inside the plot
  // area it crossed the red circle, which an equal-axes plot draws into its corners at
  // every width. For print it goes back to the corner (the A4 plot has no room below).
  var AXIS_PX = 66;  // the x axis' tick labels and title under the plot area
  // Each figure's annotations as given (plotly.js changes the layout object it draws).
  var corners = {};
  Object.keys(figures).forEach(function (name) {
    corners[name] = JSON.parse(JSON.stringify(figures[name].layout.annotations || []));
  });
  function windPlace(el, under) {
    var full = el._fullLayout;
    var given = corners[el.getAttribute("data-figure")] || [];
    var update = {};
    var changed = false;
    var height = 0;
    given.forEach(function (note, i) {
      if (!note.name || note.name.indexOf("wind-") !== 0) return;
      var shift = note.yshift || 0;
      if (note.name !== "wind-arrow") height = Math.max(height, 10 - shift);
      var y = under ? 0 : note.y;
      var yshift = under ? shift - AXIS_PX : shift;
      var now = (full.annotations || [])[i];
      if (!now || Math.abs(now.y - y) > 1e-9 || Math.abs((now.yshift || 0) - yshift) > 0.5) {
        update["annotations[" + i + "].y"] = y;
        update["annotations[" + i + "].yshift"] = yshift;
        changed = true;
      }
    });
    return { height: under ? height : 0, update: changed ? update : null };
  }

  function fitToLegend(el) {
    var full = el._fullLayout;
    if (printing || !full || !full.meta || !full.meta.legend_below || !full.legend) return null;
    var legend = full.showlegend === false ? 0 : Math.ceil(full.legend._height || 0);
    var wind = windPlace(el, true);
    var bottom = legend + 62 + (wind.height ? wind.height + 8 : 0);
    var side = el.clientWidth - full.margin.l - full.margin.r;
    side = Math.max(240, Math.min(side, Math.round(window.innerHeight * 0.7)));
    var height = side + full.margin.t + bottom;
    if (!wind.update && Math.abs(full.margin.b - bottom) < 2 && Math.abs(full.height - height) < 2) {
      return null;
    }
    // autosize: the width stays the container's (a relayout without it pins the width).
    var update = wind.update || {};
    update["margin.b"] = bottom;
    update.height = height;
    update.autosize = true;
    return Plotly.relayout(el, update);
  }

  // The toolbar (download, zoom, pan, reset: app/plots/base.py CONFIG) stays for the mouse
  // but out of the keyboard's tab order: a page of plots would otherwise put four stops
  // per plot before the links under them. plotly.js rebuilds the toolbar on some redraws,
  // so this runs after every one.
  function untab(el) {
    el.querySelectorAll(".modebar-btn").forEach(function (button) {
      button.setAttribute("tabindex", "-1");
    });
  }

  document.querySelectorAll("[data-figure]").forEach(function (el) {
    var fig = figures[el.getAttribute("data-figure")];
    if (!fig) return;
    pending.push(Plotly.newPlot(el, fig.data, fig.layout, fig.config).then(function () {
      // Every redraw (a new width through config.responsive, a relayout) refits; a fit
      // that changes nothing returns null, so this settles.
      el.on("plotly_afterplot", function () {
        untab(el);
        setTimeout(function () { fitToLegend(el); }, 0);
      });
      untab(el);
      return fitToLegend(el);
    }).then(function () {
      el.setAttribute("data-rendered", "true");
    }));
    drawn.push(el);
  });
  // When every plot is drawn, in ms from the start of the navigation (benchmarks/pages.py).
  Promise.all(pending).then(function () {
    document.documentElement.setAttribute("data-plots-drawn-ms", String(Math.round(performance.now())));
  });

  // Print: draw at the A4 width of the print stylesheet, then give the screen size back.
  // 88 mm x 75 mm (92 mm for the zones) at 96 px per inch, as in print.css.
  var printWidth = 330;
  function forPrint() {
    printing = true;
    drawn.forEach(function (el) {
      var tall = el.classList.contains("zones");
      var update = {
        width: printWidth, height: tall ? 345 : 280, "font.size": 10, "title.font.size": 12
      };
      var corner = windPlace(el, false).update;
      if (corner) Object.assign(update, corner);
      if (el.id === "plot-zones") {
        update.width = 675;
        update.height = 375;
        update.legend = {
          orientation: "v", x: 1.02, y: 1, xanchor: "left", yanchor: "top", yref: "paper"
        };
        update["margin.b"] = 50;
      } else if (el.id === "plot-landing") {
        update.showlegend = false;  // the zones plot beside it has the legend on paper
        update["margin.b"] = 50;
      }
      Plotly.relayout(el, update);
    });
  }
  function forScreen() {
    printing = false;
    drawn.forEach(function (el) {
      var fig = figures[el.getAttribute("data-figure")];
      Promise.resolve(Plotly.relayout(el, {
        width: null, height: null, autosize: true, showlegend: fig.layout.showlegend !== false,
        "font.size": fig.layout.font.size, "title.font.size": fig.layout.title.font.size,
        legend: fig.layout.legend, "margin.b": fig.layout.margin.b
      })).then(function () { return fitToLegend(el); });
    });
  }
  window.addEventListener("beforeprint", forPrint);
  window.addEventListener("afterprint", forScreen);

  document.querySelectorAll(".js-print").forEach(function (button) {
    button.hidden = false;
    button.addEventListener("click", function () { window.print(); });
  });
})();
