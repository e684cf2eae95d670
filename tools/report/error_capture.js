// Runs first (a classic script): records uncaught errors and console.error
// calls in #report-log, for people and for the browser test.
(function () {
  var n = 0;
  function record(msg) {
    var log = document.getElementById('report-log');
    n += 1;
    log.textContent += msg + '\n';
    log.className = 'has';
    log.setAttribute('data-errors', String(n));
    document.body.setAttribute('data-report-status', 'error');
  }
  window.excovRecordError = record;
  window.addEventListener('error', function (e) {
    record('error: ' + (e.message || (e.target && (e.target.src || e.target.href)) || 'unknown') + (e.filename ? ' (' + e.filename.slice(0, 60) + ':' + e.lineno + ')' : ''));
  }, true);
  window.addEventListener('unhandledrejection', function (e) {
    record('unhandled rejection: ' + (e.reason && e.reason.stack ? e.reason.stack : e.reason));
  });
  var original = console.error;
  console.error = function () {
    record('console.error: ' + Array.prototype.map.call(arguments, String).join(' '));
    return original.apply(console, arguments);
  };
})();
