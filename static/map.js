// The opt-in map view: probe one OpenStreetMap tile; if it loads, draw the zones on the tile
// map, otherwise (offline, blocked) draw the local plot and say why. The first view of the
// map shows the zones, the failure footprints and the waiver circle whole (layout.meta.fit,
// app/plots/mapview.py), the legend under the map.
(function () {
  "use strict";
  var holder = document.getElementById("map-data");
  var el = document.getElementById("map-plot");
  var status = document.getElementById("map-status");
  if (!holder || !el || typeof Plotly === "undefined") return;
  var figures = JSON.parse(holder.textContent);
  var done = false;

  // The toolbar stays for the mouse, out of the keyboard's tab order (as in results.js);
  // plotly.js rebuilds it on some redraws, so after every one.
  function untab() {
    el.querySelectorAll(".modebar-btn").forEach(function (button) {
      button.setAttribute("tabindex", "-1");
    });
  }
  function keepUntabbed() {
    untab();
    if (el.on) el.on("plotly_afterplot", untab);
  }

  // Web Mercator y of a latitude (0 at the top of the world, 1 at its bottom) and back.
  function mercY(lat) {
    var phi = Math.max(Math.min(lat, 85.0511), -85.0511) * Math.PI / 180;
    return (1 - Math.log(Math.tan(Math.PI / 4 + phi / 2)) / Math.PI) / 2;
  }
  function latOf(y) { return Math.atan(Math.sinh(Math.PI * (1 - 2 * y))) * 180 / Math.PI; }

  // The legend's height as the bottom margin and the figure's height, then the zoom (a 512 px world at zoom 0, as
  // the map library counts) and centre at which the bounds fill the map but a margin.
  function fitView() {
    var meta = (el._fullLayout && el._fullLayout.meta) || {};
    if (!meta.fit) return Promise.resolve();
    var full = el._fullLayout;
    var legend = full.showlegend === false ? 0 : Math.ceil((full.legend && full.legend._height) || 0);
    // A map about as tall as it is wide (at most 70 % of the window's height) above the
    // legend, so a phone's long legend does not squeeze the map to a strip.
    var width = full.width - full.margin.l - full.margin.r;
    var mapHeight = Math.max(280, Math.min(Math.round(width * 1.05), Math.round(window.innerHeight * 0.7)));
    var update = { "margin.b": legend + 14, height: full.margin.t + mapHeight + legend + 14, autosize: true };
    return Promise.resolve(Plotly.relayout(el, update)).then(function () {
      var size = el._fullLayout._size;
      var b = meta.fit;
      var room = 1 - 2 * (meta.fit_margin || 0.06);
      var dx = Math.max((b[2] - b[0]) / 360, 1e-9);
      var dy = Math.max(mercY(b[1]) - mercY(b[3]), 1e-9);
      var zoom = Math.log2(Math.min(size.w * room / (512 * dx), size.h * room / (512 * dy)));
      return Plotly.relayout(el, {
        "map.zoom": Math.min(Math.max(zoom, 0), 18),
        "map.center": { lon: (b[0] + b[2]) / 2, lat: latOf((mercY(b[1]) + mercY(b[3])) / 2) }
      });
    });
  }

  function drawLocal(reason) {
    if (done) return;
    done = true;
    status.textContent = "Map tiles could not be loaded (" + reason + "): showing the local plot.";
    el.setAttribute("data-view", "local");
    Plotly.newPlot(el, figures.local.data, figures.local.layout, figures.local.config).then(keepUntabbed);
  }

  function drawMap() {
    if (done) return;
    done = true;
    Plotly.newPlot(el, figures.map.data, figures.map.layout, figures.map.config).then(fitView).then(function () {
      keepUntabbed();
      status.textContent = "Map tiles loaded from tile.openstreetmap.org.";
      el.setAttribute("data-view", "map");
    }).catch(function () {
      done = false;
      Plotly.purge(el);
      drawLocal("the map could not be drawn here");
    });
  }

  if (!figures.map) {
    drawLocal("the site has no coordinates");
    return;
  }
  if (figures.tiles) {
    // Offline tiles served by this app (an uploaded MBTiles file): a raster style of our own
    // origin only (the map library wants an absolute tile URL), no probe of another host.
    var t = figures.tiles;
    var style = {
      version: 8,
      sources: {
        offline: {
          type: "raster",
          tiles: [window.location.origin + "/tiles/{z}/{x}/{y}." + t.format],
          tileSize: 256,
          minzoom: t.minzoom,
          maxzoom: t.maxzoom,
          attribution: t.attribution || ""
        }
      },
      layers: [{ id: "offline", type: "raster", source: "offline" }]
    };
    if (t.bounds) style.sources.offline.bounds = t.bounds;
    figures.map.layout.map.style = style;
    done = true;
    Plotly.newPlot(el, figures.map.data, figures.map.layout, figures.map.config).then(fitView).then(function () {
      keepUntabbed();
      status.textContent = "Offline tiles (" + t.name + ") served by this app.";
      el.setAttribute("data-view", "offline-map");
    }).catch(function () {
      done = false;
      Plotly.purge(el);
      drawLocal("the offline map could not be drawn here");
    });
    return;
  }
  var probe = new Image();
  var timer = setTimeout(function () { drawLocal("no answer in 6 s; no internet?"); }, 6000);
  probe.onload = function () { clearTimeout(timer); drawMap(); };
  probe.onerror = function () { clearTimeout(timer); drawLocal("no internet, or the tile server refused"); };
  probe.src = "https://tile.openstreetmap.org/0/0/0.png";
})();
