(function () {
  "use strict";
  var root = document.documentElement;
  var errors = [];
  function record(kind, text) {
    errors.push(kind + ": " + String(text));
    root.setAttribute("data-mrscore-errors", JSON.stringify(errors));
  }
  root.setAttribute("data-mrscore-errors", "[]");
  window.addEventListener("error", function (e) {
    record("error", e.message || (e.target && (e.target.src || e.target.tagName)) || "error");
  }, true);
  window.addEventListener("unhandledrejection", function (e) { record("rejection", e.reason); });
  document.addEventListener("securitypolicyviolation", function (e) {
    record("csp", e.violatedDirective + " " + (e.blockedURI || ""));
  });
  var consoleError = console.error;
  console.error = function () {
    record("console", Array.prototype.join.call(arguments, " "));
    return consoleError.apply(console, arguments);
  };

  function copyText(text, button) {
    function done() { button.textContent = "copied"; }
    if (navigator.clipboard && window.isSecureContext) {
      navigator.clipboard.writeText(text).then(done, function () { fallback(); });
    } else {
      fallback();
    }
    function fallback() {
      var area = document.createElement("textarea");
      area.value = text;
      document.body.appendChild(area);
      area.select();
      try { document.execCommand("copy"); done(); } catch (err) { button.textContent = "select and copy"; }
      document.body.removeChild(area);
    }
  }

  function cellKey(cell) {
    var v = cell.getAttribute("data-v");
    if (v !== null && v !== "" && !isNaN(Number(v))) { return [0, Number(v)]; }
    var t = cell.textContent.trim();
    return t === "" ? [2, ""] : [1, t.toLowerCase()];
  }

  function sortBy(table, index, th) {
    var body = table.tBodies[0];
    var ascending = th.getAttribute("aria-sort") !== "ascending";
    var heads = table.tHead.rows[0].cells;
    for (var i = 0; i < heads.length; i++) { heads[i].removeAttribute("aria-sort"); }
    th.setAttribute("aria-sort", ascending ? "ascending" : "descending");
    var rows = Array.prototype.slice.call(body.rows);
    rows.sort(function (a, b) {
      var ka = cellKey(a.cells[index]), kb = cellKey(b.cells[index]);
      if (ka[0] !== kb[0]) { return ka[0] - kb[0]; }
      var c = ka[1] < kb[1] ? -1 : (ka[1] > kb[1] ? 1 : 0);
      return ascending ? c : -c;
    });
    rows.forEach(function (r) { body.appendChild(r); });
  }

  // The leaderboard site only: the summary's terrain and fleet-size filters. The summary of
  // every filter is in the page already; this shows the rows of the chosen one and hides
  // the rankings of other terrains and fleet sizes. It computes nothing.
  function siteFilters() {
    var terrain = document.getElementById("filter-terrain");
    var fleet = document.getElementById("filter-fleet");
    if (!terrain || !fleet) { return; }
    function apply() {
      var t = terrain.value, f = fleet.value, shown = 0;
      var rows = document.querySelectorAll("#table-summary tbody tr");
      Array.prototype.forEach.call(rows, function (r) {
        r.hidden = !(r.getAttribute("data-terrain") === t && r.getAttribute("data-fleet") === f);
        if (!r.hidden) { shown++; }
      });
      document.getElementById("summary-empty").hidden = shown > 0;
      var parts = document.querySelectorAll("#rankings details[data-terrain]");
      Array.prototype.forEach.call(parts, function (d) {
        d.hidden = t !== "all" && d.getAttribute("data-terrain") !== t;
        Array.prototype.forEach.call(d.querySelectorAll("table"), function (table) {
          var heads = table.tHead ? table.tHead.rows[0].cells : [];
          var col = -1;
          for (var i = 0; i < heads.length; i++) {
            if (heads[i].textContent === "fleet_size") { col = i; }
          }
          if (col < 0) { return; }
          Array.prototype.forEach.call(table.tBodies[0].rows, function (r) {
            r.hidden = f !== "all" && r.cells[col].textContent.trim() !== f;
          });
        });
      });
      root.setAttribute("data-mrscore-filter", t + "/" + f);
    }
    terrain.addEventListener("change", apply);
    fleet.addEventListener("change", apply);
    apply();
  }

  function ready() {
    Array.prototype.forEach.call(document.querySelectorAll("button.copy"), function (b) {
      b.addEventListener("click", function () {
        var target = document.getElementById(b.getAttribute("data-target"));
        if (target) { copyText(target.textContent, b); }
      });
    });
    Array.prototype.forEach.call(document.querySelectorAll("table.sortable"), function (t) {
      var heads = t.tHead ? t.tHead.rows[0].cells : [];
      Array.prototype.forEach.call(heads, function (th, i) {
        th.setAttribute("tabindex", "0");
        th.addEventListener("click", function () { sortBy(t, i, th); });
        th.addEventListener("keydown", function (e) { if (e.key === "Enter") { sortBy(t, i, th); } });
      });
    });
    siteFilters();
    root.setAttribute("data-mrscore-tables", String(document.querySelectorAll("table").length));
  }

  function loaded() {
    var imgs = document.querySelectorAll("img");
    var ok = 0;
    Array.prototype.forEach.call(imgs, function (img) {
      if (img.complete && img.naturalWidth > 0) { ok++; } else { record("image", img.alt); }
    });
    root.setAttribute("data-mrscore-images", ok + "/" + imgs.length);
    root.setAttribute("data-mrscore-ready", "1");
  }

  if (document.readyState === "loading") {
    document.addEventListener("DOMContentLoaded", ready);
  } else {
    ready();
  }
  window.addEventListener("load", loaded);
})();
